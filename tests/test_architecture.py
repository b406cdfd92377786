"""The package's floors, drawn from its imports: no circle, nothing imports a floor above its own,
and importing the agent does not load MuJoCo."""

import ast
import pathlib
import subprocess
import sys

import pytest

PACKAGE = pathlib.Path(__file__).parent.parent / "regmpc"
# Floors from the ground up. models/ and planning/ share a floor and know nothing of each other.
FLOORS = {
    "regmpc.version": 0,
    "regmpc.common": 0,
    "regmpc.models": 1,
    "regmpc.planning": 1,
    "regmpc.regmpc": 2,
    "regmpc.pets": 3,
    "regmpc.experiments": 4,
    "regmpc.zoo": 4,  # the bridge to rl_zoo3: the zoo's algorithm names for RegularizedMPC and PETS
    "regmpc.bench": 5,  # the benchmark runner: grids of zoo algorithms
    "regmpc.app": 6,  # the command line dispatches to the experiments and the bench too
    "regmpc": 7,  # __init__ and __main__: the front door
}


def module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def floor_of(module: str) -> tuple[str, int]:
    for prefix in sorted(FLOORS, key=len, reverse=True):
        if module == prefix or module.startswith(prefix + "."):
            return prefix, FLOORS[prefix]
    raise AssertionError(f"{module} is on no floor")


def imports_of(path: pathlib.Path, package: str = "regmpc", type_only: bool = False) -> set[str]:
    """Modules of ``package`` that ``path`` imports, at any depth, except under ``if TYPE_CHECKING:``
    (those too with ``type_only``)."""
    tree = ast.parse(path.read_text())
    skipped = {
        id(node)
        for block in ast.walk(tree)
        if not type_only
        and isinstance(block, ast.If)
        and isinstance(block.test, ast.Name)
        and block.test.id == "TYPE_CHECKING"
        for node in ast.walk(block)
    }
    found = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.split(".")[0] == package}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == package:
            found.add(node.module)
    return found


GRAPH = {module_name(path): imports_of(path) for path in PACKAGE.rglob("*.py")}
TYPED_GRAPH = {module_name(path): imports_of(path, type_only=True) for path in PACKAGE.rglob("*.py")}


def test_no_module_imports_a_higher_floor_or_a_neighbouring_ground_floor():
    wrong = []
    for module, imported in GRAPH.items():
        floor, level = floor_of(module)
        for target in imported:
            target_floor, target_level = floor_of(target)
            if target_level > level or (target_level == level and target_floor != floor and level > 0):
                wrong.append(f"{module} -> {target}")
    assert not wrong, wrong


@pytest.mark.parametrize("graph", [GRAPH, TYPED_GRAPH], ids=["imports", "imports-and-type-only-imports"])
def test_no_import_circle(graph):
    def resolve(target: str) -> str:
        return target if target in graph else target.rsplit(".", 1)[0]

    visiting, done = [], set()

    def visit(module: str) -> None:
        if module in done:
            return
        assert module not in visiting, " -> ".join([*visiting[visiting.index(module) :], module])
        visiting.append(module)
        for target in graph.get(module, ()):
            target = resolve(target)
            # A package's __init__ re-exports its modules; a module importing its own package's
            # names goes through them, which is not a circle of ideas.
            if target != module and not module.startswith(target + "."):
                visit(target)
        visiting.pop()
        done.add(module)

    for module in graph:
        visit(module)


def test_importing_regmpc_does_not_load_mujoco():
    code = "import sys, regmpc, regmpc.app.cli; assert 'mujoco' not in sys.modules, 'mujoco loaded'; print('ok')"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "ok" in result.stdout, result.stderr


def test_one_progress_bar_style():
    """Every bar is drawn by common/progress.py (tqdm's rich front end, SB3's style): a tqdm.auto bar
    beside SB3's rich bar garbles the terminal."""
    envs = pathlib.Path(__file__).parent.parent / "envs"
    drawing = {
        str(path.relative_to(PACKAGE.parent)): sorted(imports_of(path, package="tqdm"))
        for path in [*PACKAGE.rglob("*.py"), *envs.rglob("*.py")]
    }
    assert {path: names for path, names in drawing.items() if names} == {"regmpc/common/progress.py": ["tqdm", "tqdm.rich"]}


def test_benchmark_scripts_stand_on_the_package_alone():
    """benchmarks/ is the top floor: its scripts import the package (whose floors are checked above),
    never each other through sys.path, and only modules that exist (test_benchmark_scripts runs them)."""
    benchmarks = PACKAGE.parent / "benchmarks"
    scripts = [*benchmarks.glob("*.py"), *benchmarks.glob("probes/*.py")]
    stems = {path.stem for path in scripts}
    from_each_other = {
        str(path.relative_to(benchmarks)): sorted(
            name for stem in stems for name in imports_of(path, package=stem) if stem != path.stem
        )
        for path in scripts
    }
    assert scripts and not {path: names for path, names in from_each_other.items() if names}
    missing = {
        str(path.relative_to(benchmarks)): sorted(
            target for target in imports_of(path) if floor_of(target) and not _exists(target)
        )
        for path in scripts
    }
    assert not {path: targets for path, targets in missing.items() if targets}


def _exists(module: str) -> bool:
    return module in GRAPH or module.rsplit(".", 1)[0] in GRAPH
