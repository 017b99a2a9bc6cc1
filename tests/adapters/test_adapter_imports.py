"""The adapters' dependencies run one way: the input events at the bottom, wire decoding and the
module-state combiner on them, the assembler and the readers beside each other on top (a reader
never imports the assembler, the assembler never a reader). Read from each module's source, every
import counted, a function's own included."""

from __future__ import annotations

import ast
from pathlib import Path

import physics_core.adapters as adapters

ROOT = Path(adapters.__file__).parent

#: module (under adapters/) -> the adapters modules it may import
ALLOWED = {
    "events": set(),
    "wire": {"structs", "events"},
    "module_states": {"structs", "events"},
    "assembly": {"events"},
    "nt.inputs": {"events", "wire", "module_states"},
    "recordings.wpilog_writer": {"structs", "recordings.errors"},
    "recordings.wpilog_reader": {"events", "wire", "module_states", "recordings.errors",
                                 "recordings.mechanism_log", "recordings.wpilog_writer"},
}


def adapter_imports(module: str, root: Path = ROOT) -> set[str]:
    """Every ``physics_core.adapters`` module ``module`` imports, as a name under adapters/."""
    tree = ast.parse((root / (module.replace(".", "/") + ".py")).read_text())
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("physics_core.adapters"):
            base = node.module[len("physics_core.adapters"):].lstrip(".")
            for alias in node.names:  # ``from physics_core.adapters import structs`` names a module
                found.add(f"{base}.{alias.name}".lstrip(".") if not base or (ROOT / base.replace(".", "/")).is_dir()
                          else base)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("physics_core.adapters."):
                    found.add(alias.name[len("physics_core.adapters."):])
    return found


def test_each_adapter_imports_only_what_sits_below_it():
    wrong = {module: sorted(adapter_imports(module) - allowed) for module, allowed in ALLOWED.items()}
    assert not any(wrong.values()), f"imports against the one-way order: {wrong}"


def test_the_check_sees_an_import_inside_a_function(tmp_path):
    """A control: the check must see a late import too (the old reader's seven were in functions)."""
    (tmp_path / "late.py").write_text("def f():\n    from physics_core.adapters.assembly import SampleAssembler\n")
    assert adapter_imports("late", tmp_path) == {"assembly"}
