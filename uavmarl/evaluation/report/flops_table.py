"""Computational cost: the forward-FLOP tables of docs/flops.md beside the paper's Table V."""
from __future__ import annotations

from pathlib import Path

from uavmarl.evaluation import paper
from uavmarl.evaluation.report.context import Context
from uavmarl.evaluation.report.format import table

TITLE = "## Computational cost (Table V)"
FLOPS_DOC = Path(__file__).resolve().parents[3] / "docs" / "flops.md"


def markdown_tables(text: str) -> list[list[str]]:
    """The Markdown tables of ``text``: runs of lines that start with ``|``."""
    tables, cur = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            tables.append(cur)
            cur = []
    return tables


def lines(ctx: Context) -> list[str]:
    tables = markdown_tables(FLOPS_DOC.read_text()) if FLOPS_DOC.is_file() else []
    if tables:
        return [TITLE, "", f"Forward FLOPs per batch element and parameters of the actors, from [docs/flops.md]"
                f"({ctx.paths.link(FLOPS_DOC)}) (`python scripts/flops.py --output docs/flops.md`), with the paper's "
                "Table V:", "", *(line for t in tables for line in (*t, ""))]
    return [TITLE, "", "`docs/flops.md` is missing; make it with `python scripts/flops.py --output docs/flops.md`. "
            "The paper's Table V (FLOPs):", "",
            *table(["net / method", "paper"], [[k, f"{v:,}"] for k, v in paper.TABLE_V_FLOPS.items()]), ""]
