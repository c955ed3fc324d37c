#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The functions a C++ file defines, and the lines of each: scripts/check_function_size.py's scanner.

The scanner is lexical, no compiler: comments, string, character and raw string literals and
preprocessor lines are blanked first, then braces are matched, and a brace block at namespace or
class level is a function body when what precedes it ends in a parameter list, optionally followed
by qualifiers (const, noexcept, override, ->, ...) or a constructor's member initializers.
Functions defined inside a function (lambdas, local classes) count as part of it. A function's
lines are counted as clang-tidy's readability-function-size counts them: the line of the closing
brace of its body minus the line of the opening brace (blank lines and comments included).
"""

import re

CLASS_KEYS = {"class", "struct", "union", "enum"}
NOT_A_NAME = {"if", "for", "while", "switch", "return", "sizeof", "alignof", "decltype", "alignas", "noexcept",
              "throw", "requires", "catch", "static_assert", "__attribute__", "__declspec", "typeid", "new",
              "delete"}
QUALIFIERS = {"const", "volatile", "override", "final", "&", "&&", "mutable", "constexpr", "try"}
ACCESS = {"public", "private", "protected"}


def preprocessor_end(text, i):
    """The end of the preprocessor line starting at i, with its continuations (and comments inside it)."""
    n = len(text)
    j = i
    while j < n and text[j] != "\n":
        if text[j] == "\\" and j + 1 < n and text[j + 1] == "\n":
            j += 2
            continue
        if text.startswith("/*", j):
            end = text.find("*/", j + 2)
            j = n if end < 0 else end + 2
            continue
        if text.startswith("//", j):
            while j < n and text[j] != "\n":
                j += 1
            break
        j += 1
    return j


def line_comment_end(text, i):
    """The end of the // comment starting at i (a backslash before the newline continues it)."""
    n = len(text)
    j = i
    while j < n and text[j] != "\n":
        if text[j] == "\\" and j + 1 < n and text[j + 1] == "\n":
            j += 1
        j += 1
    return j


def quoted_end(text, i, quote):
    """The end of the literal opened by the quote at i (its closing quote included; a newline ends it)."""
    n = len(text)
    j = i + 1
    while j < n and text[j] != quote and text[j] != "\n":
        j += 2 if text[j] == "\\" else 1
    return min(n, j + 1)


def string_span(text, i):
    """(blank from, blank to, next) of the string literal whose opening quote is at i: the quotes stay,
    so that a literal stays a token. A raw string: R"delim( ... )delim", with an optional encoding
    prefix before R."""
    k = i - 1
    while k >= 0 and (text[k].isalnum() or text[k] == "_"):
        k -= 1
    if text[k + 1:i] in ("R", "u8R", "uR", "UR", "LR"):
        open_paren = text.find("(", i + 1)
        delimiter = text[i + 1:open_paren]
        end = text.find(")" + delimiter + '"', open_paren + 1)
        j = len(text) if end < 0 else end + len(delimiter) + 2
    else:
        j = quoted_end(text, i, '"')
    return i + 1, j - 1 if j - 1 > i else j, j


def noncode_span(text, i):
    """(blank from, blank to, next) of the comment or literal starting at i, None when none does."""
    c = text[i]
    if text.startswith("//", i):
        j = line_comment_end(text, i)
        return i, j, j
    if text.startswith("/*", i):
        end = text.find("*/", i + 2)
        j = len(text) if end < 0 else end + 2
        return i, j, j
    if c == '"':
        return string_span(text, i)
    if c == "'":
        # A digit separator (1'000'000) or a character literal.
        k = i - 1
        while k >= 0 and (text[k].isalnum() or text[k] in "_.'"):
            k -= 1
        if i > 0 and k + 1 < i and text[k + 1].isdigit():
            return None
        j = quoted_end(text, i, "'")
        return i, j, j
    return None


def blank_noncode(text):
    """The text with comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = list(text)
    i = 0
    line_start = True  # only whitespace since the last newline
    while i < len(text):
        c = text[i]
        if c == "\n":
            line_start = True
            i += 1
            continue
        if line_start and c == "#":
            span = (i, preprocessor_end(text, i))
            span = span + (span[1],)
        else:
            line_start = line_start and c.isspace()
            span = noncode_span(text, i)
        if span is None:
            i += 1
            continue
        for k in range(span[0], span[1]):
            if out[k] != "\n":
                out[k] = " "
        i = span[2]
    return "".join(out)


TOKEN = re.compile(r"""
    (?P<ident>[A-Za-z_]\w*)
  | (?P<number>\.?\d[\w.']*)
  | (?P<string>"[^"\n]*")
  | (?P<punct>::|->\*|->|&&|\|\||<<=|>>=|\.\.\.|[-+*/%^&|=!<>]=|\+\+|--|<<|[{}()\[\];:,<>=.?~!&|^*/%+-])
""", re.VERBOSE)


def tokenize(code):
    """(text, line) pairs; '>>' stays two tokens so that template brackets close one at a time."""
    tokens = []
    line = 1
    pos = 0
    for m in TOKEN.finditer(code):
        line += code.count("\n", pos, m.start())
        pos = m.start()
        tokens.append((m.group(0), line))
    return tokens


def match_close(tokens, i):
    """Index of the bracket closing the one at i (any of (, [, {), skipping nested brackets."""
    pairs = {"(": ")", "[": "]", "{": "}"}
    stack = [pairs[tokens[i][0]]]
    j = i + 1
    while j < len(tokens) and stack:
        t = tokens[j][0]
        if t in pairs:
            stack.append(pairs[t])
        elif t in (")", "]", "}"):
            stack.pop()
        j += 1
    return j - 1


def groups_at_top(head):
    """Positions in head of '(' at bracket depth 0 (angle brackets counted outside parentheses)."""
    result = []
    angle = 0
    k = 0
    while k < len(head):
        t = head[k][0]
        if t in ("(", "[", "{"):
            close = match_close(head, k)
            if t == "(" and angle == 0:
                result.append((k, close))
            k = close + 1
            continue
        if t == "<":
            prev = head[k - 1][0] if k > 0 else ""
            if prev != "operator":
                angle += 1
        elif t == ">" and angle > 0:
            angle -= 1
        k += 1
    return result


def strip_template_prefix(head):
    """head without leading `template <...>` groups."""
    k = 0
    while k < len(head) and head[k][0] == "template":
        if k + 1 < len(head) and head[k + 1][0] == "<":
            depth = 0
            j = k + 1
            while j < len(head):
                t = head[j][0]
                if t == "<":
                    depth += 1
                elif t == ">":
                    depth -= 1
                    if depth == 0:
                        break
                elif t == "(":
                    j = match_close(head, j)
                j += 1
            k = j + 1
        else:
            k += 1
    return head[k:]


def is_name_token(t):
    return bool(re.match(r"[A-Za-z_]\w*$", t)) and t not in NOT_A_NAME


def skip_template_arguments_back(head, k):
    """The index before the '<' that opens the template arguments closed by the '>' at head[k] (-1 when
    nothing opens them)."""
    depth = 0
    while k >= 0:
        if head[k][0] == ">":
            depth += 1
        elif head[k][0] == "<":
            depth -= 1
            if depth == 0:
                return k - 1
        k -= 1
    return k


def function_name(head, open_paren):
    """The qualified name written before the parameter list, template arguments dropped."""
    parts = []
    k = open_paren - 1
    # operator names: operator(), operator==, operator new, ...
    j = k
    while j >= 0 and head[j][0] != "operator" and open_paren - j <= 4 and not is_name_token(head[j][0]):
        j -= 1
    if j >= 0 and head[j][0] == "operator":
        parts.append("operator" + "".join(t for t, _ in head[j + 1:open_paren]))
        k = j - 1
    else:
        if k >= 0 and head[k][0] == ">":  # f<T> (...): a specialization's arguments
            k = skip_template_arguments_back(head, k)
        if k < 0 or not is_name_token(head[k][0]):
            return None
        name = head[k][0]
        if k > 0 and head[k - 1][0] == "~":
            name = "~" + name
            k -= 1
        parts.append(name)
        k -= 1
    while k >= 1 and head[k][0] == "::":
        k -= 1
        if head[k][0] == ">":  # Box<T, N>::later: the class's arguments
            k = skip_template_arguments_back(head, k)
        if k < 0 or not is_name_token(head[k][0]):
            break
        parts.append(head[k][0])
        k -= 1
    return list(reversed(parts))


def parameter_list(head):
    """(open, close) of the parameter list when head is a function definition's declarator, else None.
    head runs from the start of the declaration to just before the body's '{' (init list included)."""
    if not head:
        return None
    top = groups_at_top(head)
    if not top:
        return None
    # A constructor's member initializers start at a single ':' after the parameter list.
    for open_paren, close in top:
        if not is_declarator_group(head, open_paren):
            continue
        k = close + 1
        if trailing_is_qualifiers(head, k):
            return open_paren, close
    return None


def is_declarator_group(head, open_paren):
    prev = head[open_paren - 1][0] if open_paren > 0 else ""
    if prev in ("noexcept", "throw", "decltype", "alignas", "__attribute__", "requires", "sizeof"):
        return False
    if any(t == "=" and (i == 0 or head[i - 1][0] != "operator") for i, (t, _) in enumerate(head[:open_paren])):
        return False  # a variable's initializer (a lambda, a call)
    return function_name(head, open_paren) is not None


def trailing_is_qualifiers(head, k):
    """True when head[k:] holds only what may follow a parameter list before a body."""
    while k < len(head):
        t = head[k][0]
        if t in QUALIFIERS:
            k += 1
        elif t in ("noexcept", "throw", "__attribute__", "alignas") and k + 1 < len(head) and head[k + 1][0] == "(":
            k = match_close(head, k + 1) + 1
        elif t == "noexcept":
            k += 1
        elif t == "[" and k + 1 < len(head) and head[k + 1][0] == "[":
            k = match_close(head, k) + 1
        elif t in ("->", "requires"):
            return True  # a trailing return type or a constraint: anything may follow
        elif t == ":":
            return True  # member initializers
        else:
            return False
    return True


def in_initializer_list(head):
    """True when head (a declarator so far) has reached a constructor's member initializers."""
    top = groups_at_top(head)
    for open_paren, close in top:
        if is_declarator_group(head, open_paren):
            k = close + 1
            while k < len(head) and head[k][0] != ":":
                k += 1
            return k < len(head) and trailing_is_qualifiers(head, close + 1)
    return False


class Function:
    def __init__(self, path, name, line, lines):
        self.path, self.name, self.line, self.lines = path, name, line, lines


def scan(tokens, path, namespaces):
    """Every function definition of one file."""
    functions = []

    def declarations(i, end, classes):
        head = []
        while i < end:
            t, line = tokens[i]
            if t == ";":
                head = []
                i += 1
                continue
            if t == "}":
                head = []
                i += 1
                continue
            if t == ":" and len(head) == 1 and head[0][0] in ACCESS:
                head = []
                i += 1
                continue
            if t == "(" or t == "[":
                close = match_close(tokens, i)
                head.extend(tokens[i:close + 1])
                i = close + 1
                continue
            if t != "{":
                head.append(tokens[i])
                i += 1
                continue
            close = match_close(tokens, i)
            stripped = strip_template_prefix(head)
            words = [w for w, _ in stripped]
            if "namespace" in words[:2] and not groups_at_top(stripped):
                name = words[words.index("namespace") + 1:]
                for w in name:
                    if is_name_token(w):
                        namespaces.add(w)
                declarations(i + 1, close, classes)
            elif words[:1] == ["extern"] and len(words) == 2 and words[1].startswith('"'):
                declarations(i + 1, close, classes)
            elif in_initializer_list(stripped) and stripped and (is_name_token(words[-1]) or words[-1] == ">"):
                # A member's brace initializer in a constructor's initializer list.
                head.extend(tokens[i:close + 1])
                i = close + 1
                continue
            elif any(w in CLASS_KEYS for w in words) and parameter_list(stripped) is None:
                key = next(k for k, w in enumerate(words) if w in CLASS_KEYS)
                # class EXPORT_MACRO Name final : public Base: the last name before the base list.
                before_bases = words[key + 1:words.index(":", key)] if ":" in words[key:] else words[key + 1:]
                names = [w for w in before_bases if is_name_token(w) and w not in CLASS_KEYS and w != "final"]
                name = names[-1] if names else None
                if words[key] != "enum":
                    declarations(i + 1, close, classes + ([name] if name else ["<anonymous>"]))
            else:
                params = parameter_list(stripped)
                if params is not None:
                    parts = function_name(stripped, params[0])
                    while len(parts) > 1 and parts[0] in namespaces:
                        parts = parts[1:]
                    name = "::".join(classes + parts) if len(parts) == 1 else "::".join(parts)
                    functions.append(Function(path, name, stripped[params[0] - 1][1] if params[0] > 0 else line,
                                              tokens[close][1] - line))
            head = []
            i = close + 1

    declarations(0, len(tokens), [])
    return functions




SELF_TEST_SOURCE = r"""
#define BRACE {
namespace outer { namespace inner {
const char* text = "} not a brace { // nor a comment";
const char* raw = R"x(} ")" {)x";
const char c = '}', d = '{', e = '\'';
const int million = 1'000'000;
/* } */ // }
template <typename T, int N = (1 > 2)>
struct Box : Base<(N > 0)>
{
  Box (int a) : a_ (a), b_ {a, '}'}, f_ ([] (int x) { return x; })
  {
    a_ = 1;
  }
  bool operator() (int x) const noexcept { return x > 0; }
  auto sum () const -> decltype (a_ + b_)
  {
    return a_ + b_;
  }
  int a_, b_;
  std::function<int (int)> f_ {nullptr};
};
template <typename T, int N>
void
Box<T, N>::later (const std::vector<int>& v)
{
  for (int k : v)
  {
    if (k) {}
  }
}
auto lambda = [] () {
  return 1;
};
int array[] = {1, 2};
class EXPORT_MACRO Named final : public Base
{
public:
  ~Named () override
  {
  }
};
} }
int
main (int argc, char** argv)
{
  return 0;
}
"""

SELF_TEST_EXPECTED = [("Box::Box", 12, 2), ("Box::operator()", 16, 0), ("Box::sum", 17, 2), ("Box::later", 26, 5),
                      ("Named::~Named", 40, 1), ("main", 46, 2)]


def self_test():
    """None when SELF_TEST_SOURCE, whose functions' names, lines and sizes are known, scans as expected,
    else what was found instead."""
    namespaces = {"outer", "inner"}
    found = [(fn.name, fn.line, fn.lines) for fn in scan(tokenize(blank_noncode(SELF_TEST_SOURCE)), "t", namespaces)]
    return None if found == SELF_TEST_EXPECTED else found
