"""Exit 0 when ecospy loads here (with oneTBB's libtbb.so.12 from the environment's lib/)."""

import ctypes
import glob
import os
import sys

for path in glob.glob(os.path.join(sys.prefix, "lib", "libtbb.so.12*"))[:1]:
    ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
import ecospy  # noqa: E402, F401
