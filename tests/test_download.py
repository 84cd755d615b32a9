"""The book's code download works as its README says, in a fresh virtual environment.

From the built site's ``ehdob-book-code.zip`` (book/_ext/ehdob_download.py):
unpack it, run the README's recipe in a new ``python -m venv`` (no system
site-packages; pip may use its cache, as a reader's would on a second try),
and execute one chapter with nbconvert in that environment.  The recipe's last
line starts JupyterLab; here it is checked that ``jupyter lab`` is installed,
and the chapter is executed headless instead.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "book" / "_ext"))
import ehdob_download  # noqa: E402


CHAPTER = "02b-sliding-mode-primer.ipynb"   # the lightest chapter that uses every kind of markup


@pytest.fixture(scope="module")
def bundle(book_html_dir, tmp_path_factory):
    zpath = book_html_dir / ehdob_download.ZIP_NAME
    assert zpath.is_file(), f"{zpath} missing: the build must write the download"
    dest = tmp_path_factory.mktemp("download")
    with zipfile.ZipFile(zpath) as zf:
        names = zf.namelist()
        zf.extractall(dest)
    return dest / ehdob_download.TOP, names


def test_bundle_holds_every_chapter_the_wheel_and_the_recipe(bundle, book_html_dir):
    top, names = bundle
    book_notebooks = sorted(p.name for p in (book_html_dir / "_sources" / "notebooks").glob("*.ipynb"))
    assert book_notebooks, "the built book has no notebook sources"
    assert sorted(p.name for p in (top / "notebooks").glob("*.ipynb")) == book_notebooks
    wheels = list(top.glob("ehdob_core-*-py3-none-any.whl"))
    assert len(wheels) == 1
    with zipfile.ZipFile(wheels[0]) as wz:
        meta = next(n for n in wz.namelist() if n.endswith(".dist-info/METADATA"))
        metadata = wz.read(meta).decode()
        assert "ehdob_core/primer.py" in wz.namelist()
    assert "Provides-Extra: book" in metadata and re.search(r"jupyterlab.*extra == \"book\"", metadata)
    recipe = _recipe(top)
    assert recipe == [line.format(wheel=wheels[0].name) for line in ehdob_download.RECIPE]
    # every page links the download (header button)
    page = (book_html_dir / "notebooks" / CHAPTER.replace(".ipynb", ".html")).read_text(encoding="utf8")
    assert f'href="../{ehdob_download.ZIP_NAME}"' in page
    assert f'href="{ehdob_download.ZIP_NAME}"' in (book_html_dir / "intro.html").read_text(encoding="utf8")


def _recipe(top: Path) -> list[str]:
    readme = (top / "README.md").read_text(encoding="utf8")
    block = re.search(r"```bash\n(.*?)```", readme, re.S)
    assert block, "README has no ```bash recipe"
    return block.group(1).strip().splitlines()


def _clean_env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "MPLBACKEND")}
    env["PATH"] = os.pathsep.join(p for p in env["PATH"].split(os.pathsep) if ".venv" not in p)
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _run_chapter(top: Path, out: Path, env: dict) -> float:
    t1 = time.perf_counter()
    run = subprocess.run(
        [str(top / ".venv" / "bin" / "python"), "-m", "nbconvert", "--to", "notebook", "--execute",
         "--ExecutePreprocessor.timeout=300", "--output", str(out), str(top / "notebooks" / CHAPTER)],
        cwd=top / "notebooks", env=env, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, f"the chapter failed in the fresh venv:\n{run.stderr[-4000:]}"
    return time.perf_counter() - t1


def _assert_package_from_wheel(top: Path, env: dict) -> None:
    check = subprocess.run([str(top / ".venv" / "bin" / "python"), "-c",
                            "import ehdob_core; print(ehdob_core.__file__)"],
                           cwd=top / "notebooks", capture_output=True, text=True, timeout=120, env=env)
    assert str(top / ".venv") in check.stdout, check.stdout + check.stderr   # the wheel, not the checkout


def test_chapter_imports_are_declared_by_the_wheel(bundle):
    """Every top-level module the chapters import is ehdob_core, the standard library, or a
    distribution that ``ehdob_core[book]`` requires (so the recipe installs it)."""
    import importlib.metadata as md
    import json

    top, _ = bundle
    wheel = next(top.glob("ehdob_core-*.whl"))
    with zipfile.ZipFile(wheel) as wz:
        meta = wz.read(next(n for n in wz.namelist() if n.endswith(".dist-info/METADATA"))).decode()
    required = {re.split(r"[\s<>=!~;\[]", line.split(":", 1)[1].strip())[0].lower().replace("_", "-")
                for line in meta.splitlines() if line.startswith("Requires-Dist:")}
    provided = {mod: {d.lower().replace("_", "-") for d in dists} for mod, dists in md.packages_distributions().items()}
    missing = {}
    for nb in sorted((top / "notebooks").glob("*.ipynb")):
        cells = json.loads(nb.read_text(encoding="utf8"))["cells"]
        code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        for mod in set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_]\w*)", code, re.M)):
            if mod in sys.stdlib_module_names or mod == "ehdob_core" or mod == "IPython":
                continue          # IPython comes with ipykernel (required)
            dists = provided.get(mod, {mod})
            if not dists & required:
                missing.setdefault(mod, []).append(nb.name)
    assert not missing, f"imported by the chapters but not required by ehdob_core[book]: {missing}"


def test_recipe_lean_fresh_venv_with_the_wheel_runs_a_chapter(bundle, tmp_path):
    """CI's variant (~30 s instead of ~2 min): a fresh venv, the downloaded wheel installed by pip
    (``--no-deps``), its dependencies taken read-only from this environment's site-packages
    (a ``.pth`` line; the checkout's editable install is not visible there), one chapter executed.
    The declared dependencies are checked by the test above; the full recipe by the test below."""
    import sysconfig

    top, _ = bundle
    env = _clean_env()
    wheel = next(top.glob("ehdob_core-*.whl"))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "venv", str(top / ".venv")], check=True, timeout=300, env=env)
    site = next((top / ".venv" / "lib").glob("python3*/site-packages"))
    (site / "zz-ehdob-test-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n", encoding="utf8")
    inst = subprocess.run([str(top / ".venv" / "bin" / "python"), "-m", "pip", "install", "-q", "--no-deps",
                           str(wheel)], capture_output=True, text=True, timeout=300, env=env)
    assert inst.returncode == 0, inst.stderr
    t_install = time.perf_counter() - t0
    _assert_package_from_wheel(top, env)
    t_run = _run_chapter(top, tmp_path / "executed.ipynb", env)
    print(f"\nlean download recipe: venv + wheel {t_install:.0f} s, chapter {t_run:.0f} s")


@pytest.mark.skipif(os.environ.get("EHDOB_FULL_DOWNLOAD_TEST") != "1",
                    reason="the full recipe installs every dependency (~1.5-2 min with a warm pip cache); "
                           "set EHDOB_FULL_DOWNLOAD_TEST=1 to run it")
def test_recipe_full_in_a_fresh_venv_runs_a_chapter(bundle, tmp_path):
    top, _ = bundle
    lines = _recipe(top)
    assert len(lines) == 3 and lines[2].startswith("jupyter lab")
    env = _clean_env()
    t0 = time.perf_counter()
    setup = subprocess.run(["bash", "-euo", "pipefail", "-c", "\n".join(lines[:2] + ["jupyter lab --version"])],
                           cwd=top, env=env, capture_output=True, text=True, timeout=900)
    t_install = time.perf_counter() - t0
    assert setup.returncode == 0, f"the recipe failed:\n{setup.stdout[-3000:]}\n{setup.stderr[-3000:]}"
    _assert_package_from_wheel(top, env)
    t_run = _run_chapter(top, tmp_path / "executed.ipynb", env)
    print(f"\nfull download recipe: install {t_install:.0f} s, chapter {t_run:.0f} s")
