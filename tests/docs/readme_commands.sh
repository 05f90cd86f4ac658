#!/bin/sh
# README commands, verbatim: every line of every ```sh block of README.md
# runs, one after another, in one empty temporary folder, with the drl
# under test on the PATH as `drl` and examples/ linked into the folder
# (the README's paths are from the top of the source tree).  A command
# must exit 0, or the code its comment states as "(exit N)".  A line
# ending in '&' (drl plc) runs in the background for the lines after it
# and is stopped at the end.  `make ...` lines are not run: make demo and
# make check are what CI runs itself, and the other targets (bench,
# fuzz, install) have their own suites (tests/cli/firsthour.sh stages an
# install).  Prints "N passed, M failed".
DRL=${DRL:-build/drl}
exec python3 - "$DRL" README.md "$(pwd)" <<'PYEOF'
import os, re, shutil, signal, subprocess, sys, tempfile

drl, readme, top = os.path.abspath(sys.argv[1]), sys.argv[2], sys.argv[3]
tmp = tempfile.mkdtemp()
work = os.path.join(tmp, "work")
bindir = os.path.join(tmp, "bin")
os.mkdir(work)
os.mkdir(bindir)
os.symlink(drl, os.path.join(bindir, "drl"))
os.symlink(os.path.join(top, "examples"), os.path.join(work, "examples"))
env = dict(os.environ, PATH=bindir + os.pathsep + os.environ.get("PATH", ""))

lines, block = [], False
for n, line in enumerate(open(readme), 1):
    if line.rstrip() == "```sh":
        block = True
    elif line.rstrip() == "```":
        block = False
    elif block and line.strip():
        lines.append((n, line.rstrip("\n")))

passed = failed = 0
def check(name, cond, detail=""):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print("FAIL: %s %s" % (name, detail))

background = []
ran = 0
for n, cmd in lines:
    if cmd.startswith("make "):
        continue
    code = cmd.split("#", 1)[0].rstrip()
    m = re.search(r"\(exit (\d+)\)", cmd)
    want = int(m.group(1)) if m else 0
    if code.endswith("&"):
        # in the background for the lines after it, stopped at the end
        p = subprocess.Popen(code[:-1], shell=True, cwd=work, env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             start_new_session=True)
        background.append((n, code, p))
        ran += 1
        continue
    try:
        r = subprocess.run(cmd, shell=True, cwd=work, env=env, timeout=300,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        got, err = r.returncode, r.stderr.decode(errors="replace")
    except subprocess.TimeoutExpired:
        got, err = "timeout", ""
    ran += 1
    check("README.md:%d: %s" % (n, code), got == want,
          "(exit %s, expected %d)\n%s" % (got, want, err[-600:]))
for n, code, p in background:
    alive = p.poll() is None
    check("README.md:%d: %s (still serving at the end)" % (n, code), alive,
          "(exit %s)\n%s" % (p.returncode, p.stderr.read().decode(errors="replace")[-300:]
                             if not alive else ""))
    if alive:
        os.killpg(p.pid, signal.SIGTERM)
        p.wait(timeout=10)
# a README with no commands would pass: it has a dozen and more
check("readme_has_its_commands", ran >= 12, "only %d commands found" % ran)
shutil.rmtree(tmp, ignore_errors=True)
print("readme commands: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
PYEOF
