# SPDX-License-Identifier: BSD-3-Clause
"""A child process that runs pcl_ppss calls for a test, so that a crash (a signal), a hang or a blown
memory limit fails the test instead of killing pytest. Each call is sent pickled; the child answers
("ok", type of the result, "", seconds) or ("raised", exception type, message, seconds)."""
import os
import pickle
import select
import struct
import subprocess
import sys

CHILD = r"""
import pickle, resource, struct, sys, time
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
import numpy as np
import pcl_ppss
from pcl_ppss import _pcl_ppss as core
source, sink = sys.stdin.buffer, sys.stdout.buffer
while True:
    head = source.read(4)
    if len(head) < 4:
        break
    name, args, kwargs = pickle.loads(source.read(struct.unpack("<I", head)[0]))
    start = time.monotonic()
    try:
        result = getattr(core, name)(*args, **kwargs)
        answer = ("ok", type(result).__name__, "", result if name == "encode" else None)
    except BaseException as e:
        answer = ("raised", type(e).__name__, str(e), None)
    data = pickle.dumps(answer + (time.monotonic() - start,))
    sink.write(struct.pack("<I", len(data)) + data)
    sink.flush()
"""


class CallFailed(AssertionError):
    """The child died (a signal, or an exit) or did not answer in time."""


class Sandbox:
    """Calls of the module in a child process with an address-space limit (bytes) and a time limit per call."""

    def __init__(self, memory_limit=3 << 30):
        self.memory_limit = memory_limit
        self.child = None

    def start(self):
        self.child = subprocess.Popen([sys.executable, "-c", CHILD, str(self.memory_limit)], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, env=dict(os.environ, OMP_NUM_THREADS="2"))

    def close(self):
        if self.child is not None:
            self.child.kill()
            self.child.wait()
            self.child = None

    def _read(self, count, deadline_seconds):
        data = b""
        fd = self.child.stdout.fileno()
        while len(data) < count:
            ready, _, _ = select.select([fd], [], [], deadline_seconds)
            if not ready:
                return None
            chunk = os.read(fd, count - len(data))
            if not chunk:
                return None
            data += chunk
        return data

    def call(self, name, *args, timeout=20.0, **kwargs):
        """(status, type name, message, value, seconds) of core.name(*args, **kwargs) in the child."""
        if self.child is None:
            self.start()
        data = pickle.dumps((name, args, kwargs))
        self.child.stdin.write(struct.pack("<I", len(data)) + data)
        self.child.stdin.flush()
        head = self._read(4, timeout)
        body = self._read(struct.unpack("<I", head)[0], timeout) if head else None
        if body is None:
            alive = self.child.poll() is None
            self.close()
            what = "did not answer within %g s" % timeout if alive else "died"
            raise CallFailed("%s(%s) %s" % (name, describe(args, kwargs), what))
        return pickle.loads(body)


def describe(args, kwargs):
    """A short text of a call's arguments (arrays by shape and dtype)."""
    def one(value):
        shape = getattr(value, "shape", None)
        if shape is not None:
            return "array%s %s" % (tuple(shape), value.dtype)
        if isinstance(value, (bytes, bytearray)):
            return "<%d bytes>" % len(value)
        return repr(value)
    return ", ".join([one(a) for a in args] + ["%s=%s" % (k, one(v)) for k, v in kwargs.items()])
