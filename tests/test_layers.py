"""The layer rule of the tree, read from the source (every import, also those inside functions):

    proofs/ -> papers/<its own paper> -> checks, engine -> models -> certify -> exact -> core

- a module imports only from its own package or from a layer below it;
- the application face (the modules at the package root: cli, recheck, report, registry, ...) may import
  anything, and nothing below it imports it (so nothing below it loads the registry);
- papers never import each other; a shipped proof imports its own paper and the layers below, never another
  paper's package;
- no import circles anywhere.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "src" / "lyapcert"
PROOFS = ROOT / "proofs"

#: layer of each package; the root modules (the application face) are above them all
LAYERS = {"core": 0, "exact": 1, "certify": 2, "models": 3, "checks": 4, "engine": 4, "papers": 5}
FACE_LAYER = 6
#: which paper each shipped proof module belongs to
PROOF_PAPER = {"ecf": "ecf", "pfp": "pfp", "vobcde": "vobcde", "rigid": "passivity", "elastic": "passivity"}


def _module_name(path: Path) -> str:
    parts = path.relative_to(LIBRARY).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in LIBRARY.rglob("*.py")}


def _resolve(name: str) -> str | None:
    """The lyapcert module a dotted name (without 'lyapcert.') refers to: itself, or the package it names."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name if name in MODULES else None


def _imports(path: Path, own: str) -> set[str]:
    found = set()
    package = own if path.name == "__init__.py" else own.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        targets = []
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".") if package else []
                base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
                prefix = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.split(".")[0] == "lyapcert":
                prefix = node.module.partition(".")[2]
            else:
                continue
            targets = [f"{prefix}.{a.name}".strip(".") for a in node.names] + [prefix]
        elif isinstance(node, ast.Import):
            targets = [a.name.partition(".")[2] for a in node.names if a.name.split(".")[0] == "lyapcert"]
        for target in targets:
            module = _resolve(target) if target else None
            if module is not None and module != own:
                found.add(module)
    # 'from lyapcert.x import y' adds both x.y (if a module) and x: keep only the most specific
    return {m for m in found if not any(o.startswith(m + ".") for o in found)} | (found & {""})


GRAPH = {name: _imports(path, name) - {""} for name, path in MODULES.items()}


def layer(module: str) -> int:
    top = module.split(".")[0]
    return LAYERS.get(top, FACE_LAYER) if "." in module or top in LAYERS else FACE_LAYER


def package(module: str) -> str:
    return module.rpartition(".")[0]


def paper(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "papers" and len(parts) > 1 else None


def _circles(graph: dict) -> list[list[str]]:
    index, low, stack, on_stack, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_rules_read_a_real_tree():
    assert len(MODULES) > 80 and sum(len(v) for v in GRAPH.values()) > 200
    assert {"papers.ecf.example", "papers.pfp.loop", "core.errors", "engine.runner", "cli"} <= set(MODULES)
    assert "core.errors" in GRAPH["engine.runner"] and "engine.runner" in GRAPH["cli"]
    assert _circles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]  # the finder finds one


def test_no_import_circles():
    assert _circles({m: {d for d in deps if d in GRAPH} for m, deps in GRAPH.items()}) == []


def test_every_import_points_down_or_within_its_package():
    upward = []
    for module, deps in GRAPH.items():
        if layer(module) == FACE_LAYER or not package(module):
            continue
        for dep in deps:
            same = package(dep) == package(module) or (dep == package(module))
            if not same and layer(dep) >= layer(module):
                upward.append(f"{module} -> {dep}")
    assert sorted(upward) == []


def test_papers_never_import_each_other():
    crossings = [f"{m} -> {d}" for m, deps in GRAPH.items() for d in deps
                 if paper(d) and paper(m) and paper(d) != paper(m)]
    assert sorted(crossings) == []


@pytest.mark.parametrize("proof_file", sorted(p.name for p in PROOFS.glob("*.py") if p.stem != "__init__"))
def test_a_proof_imports_its_own_paper_and_the_layers_below(proof_file):
    own = next(p for prefix, p in PROOF_PAPER.items() if proof_file.startswith(prefix))
    deps = _imports(PROOFS / proof_file, "proofs._") - {""}
    foreign = sorted(d for d in deps if paper(d) not in (None, own))
    assert foreign == []
    assert sorted(d for d in deps if layer(d) == FACE_LAYER) == []
