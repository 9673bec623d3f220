"""Import boundaries of the architecture: imports flow one way, no cycles, the core never sees RL.

Each package (and top-level module) may import only the rotorgym packages of
:data:`ALLOWED` and no third-party module of :data:`BANNED_THIRD_PARTY`. Every import counts,
at module level or inside a function: a lazy import is still a dependency. On top of the
layer rules the module graph must be acyclic (a cycle would make a module's meaning depend on
import order).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2] / "rotorgym"
GENERIC = {"checks", "errors", "cache", "codegen", "compile_lock", "io", "interfaces"}
RL_STACK = {"gymnasium", "gym", "stable_baselines3", "torch", "ray"}
# package -> the rotorgym packages/modules it may import (besides itself and rotorgym's version)
ALLOWED: dict[str, set[str]] = {
    "vehicle": {"io", "checks"},
    "multibody": {"checks", "errors", "cache", "codegen", "compile_lock", "io"},
    "aero": {"vehicle", "checks", "cache", "codegen", "compile_lock", "interfaces"},
    "plant": GENERIC | {"vehicle", "multibody", "aero"},
    "reduced": GENERIC | {"vehicle", "aero"},
    "mpc": GENERIC | {"vehicle", "reduced"},
    "envs": GENERIC | {"vehicle", "reduced", "mpc", "plant"},
    "runs": GENERIC | {"vehicle", "reduced", "mpc", "envs"},
    "baselines": GENERIC | {"envs", "runs"},
    "interfaces": {"vehicle"},  # for type annotations only
    "checks": set(),
    "errors": set(),
    "io": set(),
    "cache": set(),
    "codegen": {"cache", "io", "compile_lock"},
    "compile_lock": {"cache"},
}
BANNED_THIRD_PARTY: dict[str, set[str]] = {
    **{core: RL_STACK for core in ("vehicle", "multibody", "aero", "plant", "reduced", "mpc", "interfaces",
                                   "checks", "errors", "io", "cache", "codegen", "compile_lock")},
    "envs": {"stable_baselines3", "torch", "ray"},
    "runs": {"stable_baselines3", "torch", "ray"},
}
# the only third-party packages the low layers may use (besides the standard library)
THIRD_PARTY_ALLOWED: dict[str, set[str]] = {
    "vehicle": {"numpy", "tomli"},
    "aero": {"numpy", "casadi"},
    "multibody": {"numpy", "scipy", "casadi"},
    "plant": {"numpy", "scipy", "casadi", "matplotlib"},
    "reduced": {"numpy", "scipy", "casadi"},
    "checks": {"numpy"}, "errors": set(), "io": {"numpy"}, "cache": set(), "compile_lock": set(),
    "interfaces": {"numpy"},
}
# (module, third-party package): the one module that may import a package the rest of its layer may not,
# and only inside a function (the package is an optional extra: importing the module must not need it)
LAZY_THIRD_PARTY = {("runs/sweep/execute.py", "ray")}
# (module, third-party package): modules that *are* an optional extra's code (RLlib training): they
# import the package at module level, and every other rotorgym module imports them only inside a function
EXTRA_MODULES = {("baselines/rllib.py", "ray")}
STDLIB = set(sys.stdlib_module_names)
# modules of an allowed package that a package still may not import (an env never imports a controller)
BANNED_MODULES = {"envs": {"rotorgym.mpc.tracker", "rotorgym.mpc.agent"}}


def _type_checking_blocks(tree: ast.AST) -> set[int]:
    """ids of the nodes inside ``if TYPE_CHECKING:`` blocks (imports for annotations only)."""
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            inside.update(id(n) for stmt in node.body for n in ast.walk(stmt))
    return inside


def _function_bodies(tree: ast.AST) -> set[int]:
    """ids of the nodes inside function definitions (imports run only when the function does)."""
    return {id(n) for node in ast.walk(tree) if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
            for n in ast.walk(node)}


def imports_of(path: Path, runtime_only: bool = False, module_level: bool = False) -> set[str]:
    """Absolute module names imported anywhere in ``path`` (``from a import b`` gives ``a`` and
    ``a.b``); ``runtime_only`` leaves out the imports for annotations (``if TYPE_CHECKING:``),
    ``module_level`` those inside functions."""
    tree = ast.parse(path.read_text(), filename=str(path))
    skip = _type_checking_blocks(tree) if runtime_only else set()
    if module_level:
        skip |= _function_bodies(tree)
    names: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


def owner(path: Path, root: Path) -> str:
    """The package (or top-level module) a source file belongs to."""
    rel = path.relative_to(root)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def modules(root: Path) -> dict[str, Path]:
    out = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        out[".".join(parts)] = path
    return out


def violations(root: Path = ROOT) -> list[str]:
    bad = []
    for path in sorted(root.rglob("*.py")):
        pkg = owner(path, root)
        if pkg not in ALLOWED:  # cli.py and __init__.py may import everything
            continue
        for name in imports_of(path):
            top, *rest = name.split(".")
            where = f"{path.relative_to(root.parent)} imports {name}"
            if top == "rotorgym":
                if not rest or rest[0] in ("__version__",):
                    continue
                target = rest[0]
                if (root / target).is_dir() or (root / f"{target}.py").is_file():
                    if target != pkg and target not in ALLOWED[pkg]:
                        bad.append(where)
                    if any(name == m or name.startswith(m + ".") for m in BANNED_MODULES.get(pkg, ())):
                        bad.append(where)
            elif (path.relative_to(root).as_posix(), top) in LAZY_THIRD_PARTY:
                continue  # test_optional_extras_are_imported_lazily
            elif top in BANNED_THIRD_PARTY.get(pkg, set()):
                bad.append(where)
            elif pkg in THIRD_PARTY_ALLOWED and top not in STDLIB and top not in THIRD_PARTY_ALLOWED[pkg]:
                bad.append(where)
    return bad


def cycles(root: Path = ROOT) -> list[list[str]]:
    """Strongly connected components of more than one module in rotorgym's import graph (the
    imports that run: module level or inside functions, not those for annotations only)."""
    mods = modules(root)
    graph = {m: set() for m in mods}
    for m, path in mods.items():
        for name in imports_of(path, runtime_only=True):
            while name and name not in mods:
                name = name.rpartition(".")[0]
            if name and name != m and not m.startswith(name + "."):  # a submodule may import its package
                graph[m].add(name)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_import_boundaries():
    assert violations() == []


def test_no_import_cycles():
    assert cycles() == []


def test_every_package_has_rules():
    """A new package or top-level module must be given its place in the layers."""
    names = {owner(p, ROOT) for p in ROOT.rglob("*.py")} - {"cli", "__init__"}
    assert names <= set(ALLOWED), sorted(names - set(ALLOWED))


def test_the_checkers_catch_a_violation_and_a_cycle(tmp_path):
    fake = tmp_path / "rotorgym"
    (fake / "reduced").mkdir(parents=True)
    (fake / "plant").mkdir()
    (fake / "reduced" / "bad.py").write_text("import torch\nfrom rotorgym.plant import x\nimport math\n")
    (fake / "plant" / "x.py").write_text("from rotorgym.plant import y\n")
    (fake / "plant" / "y.py").write_text("import rotorgym.plant.x\n")
    assert len(violations(fake)) == 3  # torch, rotorgym.plant, rotorgym.plant.x
    assert cycles(fake) == [["rotorgym.plant.x", "rotorgym.plant.y"]]


@pytest.mark.parametrize("package", ["multibody", "aero", "plant", "reduced"])
def test_physics_core_never_imports_the_rl_stack(package):
    for path in (ROOT / package).rglob("*.py"):
        for name in imports_of(path):
            assert name.split(".")[0] not in RL_STACK, f"{path} imports {name}"


def test_the_checker_catches_the_shared_layer_importing_a_model(tmp_path):
    fake = tmp_path / "rotorgym"
    (fake / "aero").mkdir(parents=True)
    (fake / "plant").mkdir()
    (fake / "reduced").mkdir()
    (fake / "aero" / "bad.py").write_text("from rotorgym.plant.inflow import x\nimport rotorgym.reduced.model\n"
                                          "import scipy.linalg\nimport numpy\n")
    # rotorgym.plant.inflow, ...inflow.x, rotorgym.reduced.model, and scipy (aero: numpy and casadi only)
    assert len(violations(fake)) == 4


def module_level_imports(path: Path) -> set[str]:
    """Top-level names of the packages ``path`` imports when it is imported (outside functions)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    inside = _function_bodies(tree)
    names = set()
    for node in ast.walk(tree):
        if id(node) in inside:
            continue
        if isinstance(node, ast.Import):
            names.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _module_name(rel: str) -> str:
    return "rotorgym." + rel.removesuffix(".py").replace("/", ".")


def test_optional_extras_are_imported_lazily():
    """Ray (the ``distributed`` extra) is imported by the sweep's executor, inside a function, and
    by the RLlib trainer (the extra's own module), which the other modules import only inside a
    function; no other rotorgym module (cli.py and the __init__ files included) imports Ray."""
    extra_modules = {_module_name(module) for module, _ in EXTRA_MODULES}
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        imported = {name.split(".")[0] for name in imports_of(path)}
        for module, package in LAZY_THIRD_PARTY | EXTRA_MODULES:
            allowed = {m for m, p in LAZY_THIRD_PARTY | EXTRA_MODULES if p == package}
            if rel == module:
                assert package in imported, f"{rel} no longer imports {package}: update the lists"
                if (module, package) in LAZY_THIRD_PARTY:
                    assert package not in module_level_imports(path), f"{rel} imports {package} at module level"
            elif rel not in allowed:
                assert package not in imported, f"{rel} imports {package}"
        if rel not in {module for module, _ in EXTRA_MODULES}:
            eager = imports_of(path, module_level=True) & extra_modules
            assert not eager, f"{rel} imports the optional {sorted(eager)} at module level"





def test_the_lazy_import_check_catches_a_module_level_import(tmp_path):
    bad = tmp_path / "execute.py"
    bad.write_text("import ray\n\ndef f():\n    import numpy\n")
    assert module_level_imports(bad) == {"ray"}
