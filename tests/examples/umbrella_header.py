#!/usr/bin/python3
"""The umbrella header reaches every public header (docs/architecture.md §3).

    umbrella_header.py CXX INCLUDE_DIR GENERATED_INCLUDE_DIR EIGEN_INCLUDE_DIR

Asks the compiler which headers a translation unit that includes <sfrcdem/sfrcdem.hpp> reads
(-MM) and compares them with every header under include/sfrcdem but detail/ (internal). Fails
naming each public header the umbrella does not reach.
"""
import os
import subprocess
import sys
import tempfile

cxx, include, generated, eigen = sys.argv[1:5]
root = os.path.join(include, "sfrcdem")
public = set()
for folder, _, files in os.walk(root):
    for f in files:
        rel = os.path.relpath(os.path.join(folder, f), include)
        if f.endswith(".hpp") and not rel.startswith("sfrcdem/detail/"):
            public.add(os.path.realpath(os.path.join(include, rel)))
with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as tu:
    tu.write("#include <sfrcdem/sfrcdem.hpp>\n")
try:
    deps = subprocess.run([cxx, "-std=c++20", "-MM", "-I", include, "-I", generated, "-I", eigen, tu.name],
                          check=True, capture_output=True, text=True).stdout
finally:
    os.unlink(tu.name)
reached = {os.path.realpath(t) for t in deps.replace("\\\n", " ").split()[1:]}
missing = sorted(os.path.relpath(h, include) for h in public - reached)
if missing:
    sys.exit("sfrcdem.hpp does not reach: " + ", ".join(missing))
print(f"sfrcdem.hpp reaches all {len(public)} public headers")
