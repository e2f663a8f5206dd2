"""Generated tables inside hand-written documents: the one writer between a document's begin and end markers.

A generated table (the paper's claims, the converged histories, the README's performance figures, ...) sits in
its document between two HTML comments; regenerating it replaces what lies between them and keeps the prose
around it. The file is rewritten atomically (``scenarios.atomic``).
"""

from __future__ import annotations

from pathlib import Path

from scenarios.atomic import atomic_write_bytes


def update_doc_section(doc: Path, begin: str, end: str, table: str) -> None:
    """Replace the text between the markers ``begin`` and ``end`` of ``doc`` with ``table`` (ValueError naming the
    file and the markers when either is missing)."""
    doc = Path(doc)
    text = doc.read_text()
    if begin not in text or end not in text:
        raise ValueError(f"{doc}: markers {begin!r} ... {end!r} not found")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    atomic_write_bytes(doc, f"{head}{begin}\n{table}\n{end}{tail}".encode())
