#!/usr/bin/python3
"""The install tree works from a clean prefix: `cmake --install BUILD --prefix DIR`, then the
installed engines run a scene from the installed share/ folder, say their version, and the
installed plot script plots the result. Usage: test_install.py BUILD_DIR. Prints 'N passed, N failed'.
"""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Checks  # noqa: E402

build = sys.argv[1]
check = Checks()
prefix = tempfile.mkdtemp(prefix="gg_install_")
r = subprocess.run(["cmake", "--install", build, "--prefix", prefix], capture_output=True, text=True)
check("cmake --install", r.returncode == 0, r.stdout + r.stderr)
scene = os.path.join(prefix, "share", "granular-gas", "scenes", "default.toml")
check("scenes installed", os.path.exists(scene))
check("docs installed", os.path.exists(os.path.join(prefix, "share", "doc", "granular-gas", "cli.md")),
      str(os.listdir(os.path.join(prefix, "share", "doc"))) if os.path.isdir(os.path.join(prefix, "share", "doc")) else "")
env = dict(os.environ, PATH=os.path.join(prefix, "bin") + os.pathsep + os.environ.get("PATH", ""))
work = tempfile.mkdtemp(prefix="gg_install_run_")
for engine in ("edmd", "softdem"):
    exe = os.path.join(prefix, "bin", engine)
    r = subprocess.run([exe, "--version"], capture_output=True, text=True, env=env)
    check(f"installed {engine} --version", r.returncode == 0 and "git" in r.stdout and "build" in r.stdout, r.stdout)
    out = os.path.join(work, f"{engine}.h5")
    r = subprocess.run([engine, "run", scene, "--set", "particles.count=200", "--set", "run.duration=0.005",
                        "--output", out, "--quiet"], capture_output=True, text=True, env=env, cwd=work, timeout=300)
    check(f"installed {engine} runs the installed scene", r.returncode == 0 and os.path.exists(out), r.stderr)
plot = os.path.join(prefix, "share", "granular-gas", "studies", "plot_run.py")
r = subprocess.run(["/usr/bin/python3", plot, os.path.join(work, "edmd.h5"), os.path.join(work, "edmd.png")],
                   capture_output=True, text=True, env=dict(env, MPLBACKEND="Agg"), timeout=300)
check("installed plot_run.py", r.returncode == 0 and os.path.exists(os.path.join(work, "edmd.png")), r.stderr)
# The installed Python module (when this build has one): three lines in a fresh interpreter.
if os.path.isdir(os.path.join(build, "python", "granular_gas")):
    pkg = os.path.join(prefix, "lib", "python3", "dist-packages")
    check("Python module installed", os.path.exists(os.path.join(pkg, "granular_gas", "__init__.py")),
          str(os.listdir(os.path.join(prefix, "lib"))) if os.path.isdir(os.path.join(prefix, "lib")) else "")
    snippet = ("import granular_gas as gg\n"
               f"r = gg.run({scene!r}, set={{'particles.count': 200, 'run.duration': 0.005}}, output='py.h5')\n"
               "print('n =', r.summary['cooling_exponent']['n'], gg.__file__)")
    r = subprocess.run(["/usr/bin/python3", "-c", snippet], capture_output=True, text=True, cwd=work, timeout=300,
                       env=dict(os.environ, PYTHONPATH=pkg))
    check("installed module runs the installed scene", r.returncode == 0 and "n =" in r.stdout
          and r.stdout.strip().endswith(os.path.join(pkg, "granular_gas", "__init__.py")), r.stdout + r.stderr)
shutil.rmtree(prefix, ignore_errors=True)
shutil.rmtree(work, ignore_errors=True)
check.finish()
