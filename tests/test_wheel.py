"""The wheel works outside the clone: built from the source, installed into a fresh venv that cannot see
the source tree, `gpucav --version`, `gpucav list`, `gpucav show` and a tiny run from a temporary
directory; plus the case-folder and version rules in-process (issue 21).

The fresh venv is made without pip by this interpreter (`python -m venv --without-pip`); its only way to
the dependencies (warp, taichi, numpy, ...) is one ``.pth`` line naming this interpreter's site-packages.
A plain path line in a ``.pth`` does not run the ``.pth`` files of the folder it names, so the editable
install's finder (``__editable__.gpucav-*.pth`` there) never loads; the subprocess checks that gpucav and
every shipped case come from the wheel's install folder and that no path of the clone is on sys.path.
The wheel goes in with this interpreter's pip (``pip --python VENV/bin/python install --no-deps
--no-index``), which also writes the ``gpucav`` console script.  About 15 s on 2 cores.
"""
from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from gpucav import __version__, cases
from gpucav.cli import main
from gpucav.runner import git_hash, version_string

ROOT = Path(__file__).resolve().parents[1]
#: what the build reads: pyproject's package-dir maps gpucav/, kernels/ and cases/; the readme is metadata
SOURCES = ("pyproject.toml", "README.md", "gpucav", "kernels", "cases")


def _build_wheel(tmp: Path) -> Path:
    """Build from a copy of the sources (the build writes build/ and *.egg-info next to them; the clone
    stays untouched, and parallel test runs do not share a build folder)."""
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(p, src / name)
    try:
        import wheel  # noqa: F401  setuptools < 70.1 builds wheels through the `wheel` package
    except ImportError:
        try:
            import setuptools.command.bdist_wheel  # noqa: F401
        except ImportError:
            pytest.fail("building the wheel needs the `wheel` package: pip install -e '.[test]'")
    dist = tmp / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
                        "--no-index", "-w", str(dist), str(src)], capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout + r.stderr
    (whl,) = dist.glob("gpucav-*.whl")
    return whl


def _dependency_dirs() -> list[str]:
    """This interpreter's site-packages (where warp, taichi, numpy live), never a folder of the clone."""
    dirs = [*site.getsitepackages(), sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    out = []
    for d in dirs:
        p = Path(d).resolve()
        in_clone = p.is_relative_to(ROOT) and ".venv" not in p.relative_to(ROOT).parts
        if p.is_dir() and not in_clone and str(p) not in out:
            out.append(str(p))
    return out


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv, wheel, env): the wheel installed into a fresh venv; env has no PYTHONPATH / GPUCAV_CASES."""
    tmp = tmp_path_factory.mktemp("wheel")
    whl = _build_wheel(tmp)
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=60)
    py = venv / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    (Path(purelib) / "gpucav_test_dependencies.pth").write_text("\n".join(_dependency_dirs()) + "\n")
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps",
                        "--no-index", str(whl)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "GPUCAV_CASES", "VIRTUAL_ENV")}
    env["PYTHONNOUSERSITE"] = "1"
    return venv, whl, env, Path(purelib)


def _gpucav(installed, *args, cwd: Path, extra_env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    venv, _, env, _ = installed
    r = subprocess.run([str(venv / "bin" / "gpucav"), *args], cwd=cwd, env={**env, **(extra_env or {})},
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"gpucav {' '.join(args)} -> {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


def test_wheel_carries_every_case_and_data_file(installed):
    _, whl, _, _ = installed
    names = set(zipfile.ZipFile(whl).namelist())
    shipped = {p.relative_to(ROOT / "cases").as_posix() for p in (ROOT / "cases").rglob("*")
               if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"}
    assert shipped and any(s.startswith("data/") for s in shipped)
    missing = sorted(s for s in shipped if f"gpucav/case_files/{s}" not in names)
    assert not missing, f"not in the wheel: {missing}"
    meta = zipfile.ZipFile(whl).read(f"gpucav-{__version__}.dist-info/METADATA").decode()
    assert f"Version: {__version__}\n" in meta  # the version's one source is gpucav.__version__
    assert "Requires-Python: <3.14,>=3.10" in meta


def test_installed_gpucav_does_not_see_the_clone(installed, tmp_path):
    venv, _, env, purelib = installed
    probe = ("import json, sys, gpucav, gpucav.cases as c\n"
             "print(json.dumps({'file': gpucav.__file__, 'path': sys.path, 'cases': str(c.cases_dir()),\n"
             "  'finders': [type(f).__name__ for f in sys.meta_path],\n"
             "  'editable': [m for m in sys.modules if 'editable' in m]}))")
    r = subprocess.run([str(venv / "bin" / "python"), "-c", probe], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout)
    assert Path(got["file"]).resolve().is_relative_to(purelib.resolve()), got["file"]
    assert Path(got["cases"]) == purelib / "gpucav" / "case_files"
    assert not got["editable"] and not any("Editable" in f for f in got["finders"]), got
    inside = [p for p in got["path"] if p and Path(p).resolve().is_relative_to(ROOT)
              and ".venv" not in Path(p).resolve().relative_to(ROOT).parts]
    assert not inside, f"the clone is on the installed venv's sys.path: {inside}"


def test_installed_version_list_show_and_a_tiny_run(installed, tmp_path):
    r = _gpucav(installed, "--version", cwd=tmp_path)
    assert r.stdout.strip() == f"gpucav {__version__}"  # no clone, so no git commit
    listed = _gpucav(installed, "list", cwd=tmp_path).stdout
    names = {line.split()[0] for line in listed.splitlines() if line.strip()}
    assert names == {p.stem for p in (ROOT / "cases").glob("*.py") if not p.stem.startswith("_")}
    assert "cannot load" not in listed, listed
    # a case that loads a sibling case file, and one that reads cases/data/
    for name in ("fig09_wall_jet", "fig28_al7075_plate"):
        _gpucav(installed, "show", name, cwd=tmp_path)
    out = tmp_path / "o"
    r = _gpucav(installed, "run", "fig02_spherical_bubble", "--device", "cpu", "--no-progress", "--out", "o",
                "--set", "time.t_end=1e-6", "--set", "output.plots=false", cwd=tmp_path)
    assert "outputs in o" in r.stdout
    for f in ("case.json", "summary.json", "series.h5", "checkpoints/final.h5"):
        assert (out / f).is_file(), f
    run = json.loads((out / "case.json").read_text())["run"]
    assert run["gpucav"] == __version__ and run["git"] is None
    assert not (tmp_path / "runs").exists()


def test_installed_user_cases_by_path_and_by_folder(installed, tmp_path):
    """A case file outside any case folder runs by path; GPUCAV_CASES adds a folder to the shipped cases."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "my_bubble.py").write_text(
        'DESCRIPTION = "my own bubble"\n'
        "from gpucav.cases import apply_overrides, load_module\n"
        "def make_case(**overrides):\n"
        "    base = load_module('fig02_spherical_bubble').make_case()\n"
        "    return apply_overrides(base, {'name': 'my_bubble', **overrides})\n")
    r = _gpucav(installed, "show", str(mine / "my_bubble.py"), cwd=tmp_path)
    assert 'name = "my_bubble"' in r.stdout
    listed = _gpucav(installed, "list", cwd=tmp_path, extra_env={"GPUCAV_CASES": str(mine)}).stdout
    names = [line.split()[0] for line in listed.splitlines() if line.strip()]
    assert "my_bubble" in names and "fig02_spherical_bubble" in names and names == sorted(names)
    _gpucav(installed, "show", "my_bubble", cwd=tmp_path, extra_env={"GPUCAV_CASES": str(mine)})


def test_case_dirs_add_folders_first_and_shadow(tmp_path, monkeypatch):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        d.mkdir()
    (a / "fig02_spherical_bubble.py").write_text("")  # shadows the shipped case of that name
    (b / "fig02_spherical_bubble.py").write_text("")
    (b / "_helper.py").write_text("")
    monkeypatch.setenv("GPUCAV_CASES", os.pathsep.join([str(a), str(b)]))
    assert cases.case_dirs() == [a, b, cases.cases_dir()]
    found = cases.available()
    assert found["fig02_spherical_bubble"] == a / "fig02_spherical_bubble.py"
    assert "_helper" not in found and "rayleigh_collapse" in found
    monkeypatch.delenv("GPUCAV_CASES")
    assert cases.case_dirs() == [cases.cases_dir()] == [ROOT / "cases"]  # a clone uses its own cases/


def test_version_in_a_clone_names_the_commit(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    printed = capsys.readouterr().out.strip()
    assert printed == version_string() and printed.startswith(f"gpucav {__version__}")
    if (ROOT / ".git").exists():
        assert git_hash() and f"(git {git_hash()})" in printed
