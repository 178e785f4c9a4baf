"""The import rules of the tree, read from the source (every import, also those inside functions):

- no import circles among lyapcert's modules;
- only the application face loads the registry (the library never loads the proofs it serves);
- the engine and the generic layers import no paper's modules, and no paper imports another's;
- a shipped proof imports its own paper's modules and the generic library, never another paper's.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIBRARY = ROOT / "src" / "lyapcert"
PROOFS = ROOT / "proofs"

#: the application face: may import anything
FACE = {"cli", "recheck", "rederive", "gainset_check", "registry", "report", "claims", "plotting", "__init__"}
#: the paper packages-to-be, by module name
PAPERS = {
    "ecf": lambda n: n.startswith("ecf_"),
    "pfp": lambda n: n.startswith("pfp_") or n in ("quaternion", "rigid_body", "contact_env"),
    "vobcde": lambda n: n.startswith(("observer_tracking", "tracking_")) or n == "friction",
    "passivity": lambda n: n.startswith(("elastic_", "setpoint")) or n in ("output_feedback", "output_injection_setpoint"),
}
#: which paper each shipped proof module belongs to
PROOF_PAPER = {"ecf": "ecf", "pfp": "pfp", "vobcde": "vobcde", "rigid": "passivity", "elastic": "passivity"}


def paper_of(module: str) -> str | None:
    return next((paper for paper, belongs in PAPERS.items() if belongs(module)), None)


def _imports(path: Path, package_relative: bool) -> set[str]:
    """lyapcert module names a file imports, wherever the import stands."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and package_relative:
                found.update([node.module.split(".")[0]] if node.module else [a.name for a in node.names])
            elif node.level == 0 and node.module and node.module.split(".")[0] == "lyapcert":
                parts = node.module.split(".")
                found.update([parts[1]] if len(parts) > 1 else [a.name for a in node.names])
        elif isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "lyapcert" and len(parts) > 1:
                    found.add(parts[1])
    return found


MODULES = {p.stem: p for p in LIBRARY.glob("*.py")}
GRAPH = {name: _imports(path, True) & set(MODULES) for name, path in MODULES.items()}


def _circles(graph: dict) -> list[list[str]]:
    index, low, stack, on_stack, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
            if len(component) > 1 or v in graph[v]:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_rules_read_a_real_tree():
    assert len(MODULES) > 60 and sum(len(v) for v in GRAPH.values()) > 200
    assert all(paper_of(n) for n in ("ecf_example", "pfp_loop", "tracking_simulation", "elastic_joint"))
    assert _circles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]  # the finder finds one


def test_no_import_circles():
    assert _circles(GRAPH) == []


def test_only_the_application_face_loads_the_registry():
    assert sorted(n for n, deps in GRAPH.items() if "registry" in deps and n not in FACE) == []


def test_no_paper_is_imported_by_the_engine_or_by_another_paper():
    crossings = []
    for module, deps in GRAPH.items():
        if module in FACE:
            continue
        for dep in deps:
            if paper_of(dep) is not None and paper_of(dep) != paper_of(module):
                crossings.append(f"{module} ({paper_of(module) or 'library'}) -> {dep} ({paper_of(dep)})")
    assert sorted(crossings) == []


@pytest.mark.parametrize("proof_file", sorted(p.name for p in PROOFS.glob("*.py") if p.stem != "__init__"))
def test_a_proof_imports_only_its_own_paper(proof_file):
    own = next(paper for prefix, paper in PROOF_PAPER.items() if proof_file.startswith(prefix))
    foreign = sorted(d for d in _imports(PROOFS / proof_file, False) if paper_of(d) not in (None, own))
    assert foreign == []
