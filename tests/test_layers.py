"""The layer order of docs/architecture.md, enforced: a module imports only from its own layer
or the layers below it, and nothing but a command-line module imports a command-line module.
A new back-edge fails here (imports under ``if TYPE_CHECKING:`` are annotations, not
dependencies, and are skipped)."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "railwear"

#: lowest first (docs/architecture.md, "Layers"): shared foundations; profiles; contact; track;
#: vehicle; the scenario (it combines them); the simulation; the study
LAYERS = [
    ("foundation", ("railwear", "railwear.errors", "railwear.conventions", "railwear.provenance",
                    "railwear.parameter_files", "railwear.dataframes")),
    ("profiles", ("railwear.profiles",)),
    ("contact", ("railwear.contact",)),
    ("track", ("railwear.track",)),
    ("vehicle", ("railwear.vehicle",)),
    ("scenario", ("railwear.scenario",)),
    ("dynamics", ("railwear.dynamics",)),
    ("study", ("railwear.study",)),
]


def is_cli(module: str) -> bool:
    return module == "railwear.cli" or module.endswith((".cli", "_cli"))


def layer_of(module: str) -> int:
    best, best_len = -1, -1
    for i, (_name, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best_len:
                best, best_len = i, len(p)
    assert best >= 0, f"{module}: no layer (add it to tests/test_layers.py LAYERS)"
    return best


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                for n in ast.walk(sub):
                    if hasattr(n, "lineno"):
                        lines.add(n.lineno)
    return lines


def imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported railwear module) of every import in the file, function-level ones too."""
    tree = ast.parse(path.read_text())
    skip = _type_checking_lines(tree)
    me = _module_name(path)
    out = []
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("railwear")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative import: resolve against the package
                base = me.split(".")[: -node.level + (1 if path.name == "__init__.py" else 0)
                                     or None]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("railwear"):
                out.append((node.lineno, mod))
    return out


def violations() -> list[str]:
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        me = _module_name(path)
        for line, target in imports(path):
            if is_cli(me):
                continue  # the command line may use anything
            where = f"{path.relative_to(SRC.parent)}:{line}: {me} imports {target}"
            if is_cli(target):
                bad.append(where + " (a command-line module)")
            elif layer_of(target) > layer_of(me):
                bad.append(f"{where} ({LAYERS[layer_of(me)][0]} -> "
                           f"{LAYERS[layer_of(target)][0]}: a higher layer)")
    return bad


def test_no_module_imports_a_higher_layer():
    assert violations() == []


def test_the_report_draws_results_and_computes_no_physics():
    """The study report reads the study's own results (summary, histories, the wear profiles
    of ``railwear.study.wear_profiles``); it imports no physics package."""
    physics = ("railwear.profiles", "railwear.contact", "railwear.track", "railwear.vehicle",
               "railwear.dynamics")
    bad = [t for _, t in imports(SRC / "study" / "report.py") if t.startswith(physics)]
    assert bad == []


def test_the_check_sees_a_back_edge(tmp_path, monkeypatch):
    """The checker itself: a contact module importing the scenario, or the simulation importing
    a command-line module, is reported."""
    assert layer_of("railwear.scenario") > layer_of("railwear.contact.geometry")
    assert is_cli("railwear.contact.cli") and is_cli("railwear.contact.creep_cli")
    assert not is_cli("railwear.dynamics.simulate")
    fake = tmp_path / "railwear" / "contact" / "fake.py"
    fake.parent.mkdir(parents=True)
    fake.write_text("from railwear.scenario import Scenario\n"
                    "def f():\n    from railwear.contact.cli import main\n")
    monkeypatch.setattr("tests.test_layers.SRC", tmp_path / "railwear")
    found = violations()
    assert len(found) == 2 and "higher layer" in found[0] and "command-line" in found[1]


def test_import_linter_contracts_are_kept():
    """Issue 22 item 6: the layers of docs/architecture.md and the absence of import cycles
    between the modules of each package, as import-linter contracts ([tool.importlinter] in
    pyproject.toml; `lint-imports`), beside the AST check above (which also sees the
    function-level imports the way this project counts them)."""
    import subprocess
    import sys

    exe = Path(sys.executable).parent / "lint-imports"
    assert exe.is_file(), "import-linter is a test dependency (pyproject.toml [test])"
    res = subprocess.run([str(exe), "--no-cache"], capture_output=True, text=True,
                         cwd=SRC.parents[1], timeout=300)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-2000:]
    assert "2 kept, 0 broken" in res.stdout
