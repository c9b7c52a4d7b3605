"""The packages depend one way (README, "Layout"): every module's imports, at module level and
inside functions, read with `ast` and mapped to the part of the code they belong to.

The parts: the engine (`scoring.engine`, with `scoring`'s own `__init__` and `__main__`, which
`python -m scoring` and the client run without Django), the client, the portal's base layer
(what every app may use: roles, the API's base view and error shape, the domain-error base,
request guards, downloads), each app's domain (models, services, selectors, tasks, ...), each
app's interface (views, api, urls, admin, forms, presenters, management commands: they
translate HTTP and the command line, and may show what apps above theirs hold), and the
portal's wiring (the URL maps, the home page, the demo), above all of them.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
APPS = ("catalog", "groundtruth", "submissions", "scoring")
PACKAGES = (*APPS, "portal", "rawseeds_client")
ENGINE = "scoring.engine"
CLIENT = "rawseeds_client"
PORTAL_BASE = "portal base"
PORTAL_WIRING = "portal wiring"
# The portal's modules that import apps: the URL maps, the home page, the demo benchmark.
WIRING_MODULES = (
    "portal.urls",
    "portal.api.urls",
    "portal.views",
    "portal.demo",
    "portal.management.commands.seed_demo",
)
# An app's modules that translate HTTP or the command line (its interface).
INTERFACE_MODULES = ("views", "api", "urls", "admin", "forms", "presenters", "management")


@dataclass(frozen=True)
class Import:
    source: str  # the importing module
    target: str  # the imported module
    where: str  # path:line
    in_function: bool


def _within(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def part_of(module: str) -> str | None:
    """The part of the code `module` belongs to; None for anything not ours."""
    top = module.split(".")[0]
    if top not in PACKAGES:
        return None
    if _within(module, ENGINE) or module in ("scoring", "scoring.__main__"):
        return ENGINE
    if top == CLIENT:
        return CLIENT
    if top == "portal":
        if any(_within(module, wiring) for wiring in WIRING_MODULES):
            return PORTAL_WIRING
        return PORTAL_BASE
    second = module.split(".")[1] if "." in module else ""
    return f"{top} interface" if second in INTERFACE_MODULES else top


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(name: str) -> bool:
    path = ROOT.joinpath(*name.split("."))
    return path.with_suffix(".py").is_file() or (path / "__init__.py").is_file()


def _targets(node: ast.Import | ast.ImportFrom, package: str) -> Iterator[str]:
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
        return
    if node.level:  # relative: from the importing module's package
        base = package.split(".")[: len(package.split(".")) - node.level + 1]
        module = ".".join([*base, node.module] if node.module else base)
    else:
        module = node.module or ""
    for alias in node.names:
        # `from scoring import views` imports the module scoring.views, not the package.
        name = f"{module}.{alias.name}"
        yield name if _is_module(name) else module


def _imports_of(path: Path) -> Iterator[Import]:
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    text = path.read_text(encoding="utf-8")
    yield from _imports_in(text, module=module, package=package, name=path.relative_to(ROOT))


def _imports_in(text: str, *, module: str, package: str, name: object) -> Iterator[Import]:
    tree = ast.parse(text, filename=str(name))
    in_function: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            in_function.update(id(inner) for inner in ast.walk(node) if inner is not node)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for target in _targets(node, package):
                yield Import(
                    source=module,
                    target=target,
                    where=f"{name}:{node.lineno}",
                    in_function=id(node) in in_function,
                )


def every_import() -> list[Import]:
    found = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            if "migrations" not in path.parts:
                found.extend(_imports_of(path))
    return found


def _between_parts(imports: list[Import]) -> list[Import]:
    return [
        i
        for i in imports
        if part_of(i.target) is not None and part_of(i.target) != part_of(i.source)
    ]


def _cycles(edges: dict[tuple[str, str], list[str]]) -> list[list[str]]:
    """Each strongly connected group of parts of more than one, as a list of parts."""
    graph: dict[str, set[str]] = {}
    for source, target in edges:
        graph.setdefault(source, set()).add(target)
        graph.setdefault(target, set())

    def reachable(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for nxt in graph[todo.pop()]:
                if nxt not in seen:
                    seen.add(nxt)
                    todo.append(nxt)
        return seen

    reach = {part: reachable(part) for part in graph}
    groups = {frozenset(p for p in reach[part] if part in reach[p]) for part in graph}
    return sorted(sorted(group) for group in groups if len(group) > 1)


def test_the_parts_depend_one_way() -> None:
    edges: dict[tuple[str, str], list[str]] = {}
    for found in _between_parts(every_import()):
        key = (part_of(found.source), part_of(found.target))
        edges.setdefault(key, []).append(f"{found.where} imports {found.target}")
    problems = []
    for group in _cycles(edges):
        problems.append(f"a cycle between {', '.join(group)}:")
        for (source, target), where in sorted(edges.items()):
            if source in group and target in group:
                problems.extend(f"  {source} -> {target}: {line}" for line in sorted(set(where)))
    assert not problems, "\n".join(problems)


def test_no_import_inside_a_function_crosses_parts() -> None:
    """Such an import is how a cycle hides: once the parts depend one way, every import of
    another part stands at the top of its module."""
    hidden = {
        f"{found.where} imports {found.target}"
        for found in _between_parts(every_import())
        if found.in_function
    }
    assert not hidden, "\n".join(sorted(hidden))


def test_the_engine_and_the_client_import_no_django_and_no_app() -> None:
    """The engine is the portal's and the client's library, and `python -m scoring` runs it
    alone; the client needs requests and the engine only."""
    refused = []
    for found in every_import():
        part = part_of(found.source)
        if part not in (ENGINE, CLIENT):
            continue
        top = found.target.split(".")[0]
        allowed = {ENGINE} if part == ENGINE else {ENGINE, CLIENT}
        if top in ("django", "rest_framework", "celery") or (
            part_of(found.target) is not None and part_of(found.target) not in allowed
        ):
            refused.append(f"{found.where} imports {found.target}")
    assert not refused, "\n".join(refused)


def test_the_walk_sees_imports_inside_functions_and_relative_ones() -> None:
    text = (
        "from scoring.models import Score\n"
        "from . import selectors\n"
        "def later():\n"
        "    from scoring import views\n"
    )
    imports = list(
        _imports_in(text, module="submissions.example", package="submissions", name="example")
    )
    assert [(i.target, i.in_function) for i in imports] == [
        ("scoring.models", False),
        ("submissions.selectors", False),
        ("scoring.views", True),
    ]
    assert part_of("submissions.views.page") == "submissions interface"
    assert part_of("scoring.engine.ate") == part_of("scoring") == ENGINE
    assert part_of("portal.api.errors") == PORTAL_BASE
    assert part_of("portal.api.urls") == PORTAL_WIRING
