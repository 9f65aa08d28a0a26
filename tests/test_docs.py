"""The documents a newcomer reads first: the README's size, every relative link, and the
equation index naming functions that exist in the modules it links."""

from __future__ import annotations

import ast
from pathlib import Path
import re

import pytest

from node_processes import WORKSPACE
from workspace import README

README_MAX_BYTES = 10_240
EQUATIONS = WORKSPACE / 'docs' / 'equations.md'
DOCUMENTS = [README, *sorted((WORKSPACE / 'docs').rglob('*.md')),
             *sorted(WORKSPACE.glob('src/*/README.md')),
             WORKSPACE / 'tests' / 'regression' / 'README.md']
LINK = re.compile(r'\[[^\]]*\]\(([^)#\s]+)(?:#[^)]*)?\)')


def relative_links(document: Path) -> list[str]:
    return [target for target in LINK.findall(document.read_text())
            if not re.match(r'[a-z]+:', target)]


def defined_names(module: Path) -> set[str]:
    """`name` and `Class.name` for every function and class the module defines."""
    names: set[str] = set()
    for node in ast.parse(module.read_text()).body:
        if isinstance(node, ast.FunctionDef | ast.ClassDef):
            names.add(node.name)
        if isinstance(node, ast.ClassDef):
            names.update(f'{node.name}.{item.name}' for item in node.body
                         if isinstance(item, ast.FunctionDef))
    return names


def test_readme_is_at_most_10_kb():
    assert len(README.read_bytes()) <= README_MAX_BYTES


@pytest.mark.parametrize('document', DOCUMENTS, ids=lambda p: str(p.relative_to(WORKSPACE)))
def test_every_relative_link_resolves(document: Path):
    missing = [target for target in relative_links(document)
               if not (document.parent / target).exists()]
    assert not missing, missing


def index_rows() -> list[tuple[str, Path, list[str]]]:
    """(report reference, module, names after its link) for every link of the index."""
    rows = []
    for line in EQUATIONS.read_text().splitlines():
        cells = [cell.strip() for cell in line.strip('|').split('|')]
        if len(cells) != 3 or not cells[2].startswith('[`'):
            continue
        # a cell holds one or more "[`module.py`](path) `name`, `name`" groups
        for target, names in re.findall(r'\]\(([^)]+\.py)\)([^\[]*)', cells[2]):
            rows.append((cells[0], EQUATIONS.parent / target, re.findall(r'`([\w.]+)`', names)))
    return rows


def test_the_equation_index_covers_the_report():
    cited = ' '.join(reference for reference, _, _ in index_rows())
    for reference in ('eq. 1.1', 'eq. 1.4', 'eq. 1.7', 'eq. 1.8–1.10', 'eq. 1.12', 'eq. 1.13',
                      '§2.2', '§3.2', 'Table 1.1', 'eq. 5.24', 'eq. 6.1', 'eq. 7.12–7.13'):
        assert reference in cited, reference


def test_every_indexed_function_exists_in_its_module():
    rows = index_rows()
    assert len(rows) > 30
    for reference, module, names in rows:
        assert module.is_file(), (reference, module)
        missing = set(names) - defined_names(module)
        assert not missing, (reference, module.name, missing)


def test_the_readme_links_the_equation_index():
    assert 'docs/equations.md' in relative_links(README)
