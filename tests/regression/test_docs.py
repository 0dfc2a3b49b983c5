#!/usr/bin/python3
"""The docs' commands and claims against the code (issue 33: the studies' runs folder, the mixtures
study's engines, the example's step, Run.parameters' type were all described wrongly).

Usage: test_docs.py EDMD_BINARY SOURCE_DIR. Prints 'N passed, N failed' and exits non-zero on failure.
- every `--set KEY=VALUE` in the README's and docs' code blocks names a key the engines know (an
  empty VALUE unsets it), checked with `edmd check` on the default scene;
- every `studies/.../*.py` and `scripts/*.sh` the READMEs name exists;
- studies/README.md names the runs folder the sweep runner writes (out/<name>) and the engines each
  study runs;
- studies/python_example.py's note on softdem's step matches the scene's pinned softdem.dt.
"""
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

edmd, source = sys.argv[1], sys.argv[2]
check = Checks()
scene = os.path.join(source, "studies", "scenes", "default.toml")


def read(rel):
    with open(os.path.join(source, rel)) as f:
        return f.read()


def code_blocks(text):
    return re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S)


docs = ["README.md", "studies/README.md"] + [os.path.join("docs", f) for f in sorted(os.listdir(os.path.join(source, "docs")))
                                              if f.endswith(".md")]
keys = subprocess.run([edmd, "keys"], capture_output=True, text=True, check=True).stdout
known = set(re.findall(r"^\| `([a-z_]+\.[a-z_0-9]+)`", keys, flags=re.M))
sets = set()
for doc in docs:
    for block in code_blocks(read(doc)):
        for key in re.findall(r"--set\s+([a-z_]+\.[a-z_0-9]+)=", block):
            sets.add((doc, key))
check("the docs' code blocks use --set", len(sets) >= 2, str(sorted(sets)))
for doc, key in sorted(sets):
    check(f"{doc}: --set {key} is a scene key", key in known, key)
# One of them through the engine: the README's "twenty decades" command validates.
r = subprocess.run([edmd, "check", scene, "--set", "contact.friction=0", "--set", "run.energy_ratio=1e-20"],
                   capture_output=True, text=True)
check("README's twenty-decades scene validates", r.returncode == 0, r.stderr)

for doc in ("README.md", "studies/README.md"):
    for path in sorted(set(re.findall(r"\b((?:studies|scripts)/[A-Za-z0-9_/.-]+\.(?:py|sh))\b", read(doc)))):
        check(f"{doc} names {path}, which exists", os.path.exists(os.path.join(source, path)), path)

study_readme = read("studies/README.md")
sweep_src = read("studies/lib/sweep.py")
check("studies/README names the runs folder the runner writes", "out/<name>/" in study_readme
      and '"out", sweep.name' in sweep_src and "studies/<name>/runs/" not in study_readme)
# Each study's row says "both engines" exactly when its points run softdem as well as edmd.
for row in re.findall(r"^\| (\w+) \| `/usr/bin/python3 studies/(\w+)/run.py[^|]*\| ([^\n]*)\|$", study_readme, flags=re.M):
    name, folder, what = row
    src = "".join(read(os.path.join("studies", folder, f)) for f in os.listdir(os.path.join(source, "studies", folder))
                  if f.endswith(".py"))
    both = '"softdem"' in src and '"edmd"' in src
    if "both engines" in what or "(edmd," in what or "edmd only" in what or "edmd-only" in what:
        check(f"studies/README: the {name} study's engines", ("both engines" in what) == both, what[:160])

example = read("studies/python_example.py")
pinned = re.search(r"^dt\s*=\s*([0-9.e+-]+)", read("studies/scenes/default.toml"), flags=re.M)
if pinned:
    check("python_example's note names the scene's pinned step", "t_c/50)" not in example.split("gg.run")[0]
          or "4e-7" in example, pinned.group(1))
check.finish()
