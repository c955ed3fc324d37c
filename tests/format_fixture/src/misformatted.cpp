// SPDX-License-Identifier: BSD-3-Clause
// A file out of .clang-format's layout: the check must name it.
int  misformatted(int x){return x;}
