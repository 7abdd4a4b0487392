"""Writes the table of box_depth statistics in docs/conventions.md from rf.box_depth_statistics().

python scripts/statistics_table.py          rewrite the table between its markers
python scripts/statistics_table.py --check  exit 1 when the committed table differs
"""

import sys
from pathlib import Path

import rangefuse as rf

DOC = Path(__file__).resolve().parents[1] / "docs" / "conventions.md"
BEGIN, END = "<!-- statistics table: scripts/statistics_table.py -->", "<!-- end of statistics table -->"
SIGMA = {"as_mean": "σ/√n", "as_median": "√(π/2)·σ/√n", "one_pixel": "σ"}


def table() -> str:
    lines = ["| stat | options | robust | DepthMap σ | definition |", "|---|---|---|---|---|"]
    for row in rf.box_depth_statistics():
        options = ", ".join(f"`{name}`" for name in row.options) or "none"
        robust = "yes" if row.robust else "no"
        summary = row.summary.replace("|", "\\|")  # a literal bar inside a Markdown table cell
        lines.append(f"| `{row.name}` | {options} | {robust} | {SIGMA[row.efficiency]} | {summary} |")
    return "\n".join(lines)


def rewritten(text: str) -> str:
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{table()}\n{END}{tail}"


def main() -> int:
    text = DOC.read_text(encoding="utf-8")
    new = rewritten(text)
    if "--check" in sys.argv[1:]:
        if new != text:
            print(f"{DOC} is out of date: run python scripts/statistics_table.py")
            return 1
        return 0
    DOC.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
