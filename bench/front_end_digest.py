"""Differential harness for the front end: one line per input with the text of its diagnostics
and the hash of its Plan, to compare two checkouts (before / after an optimisation).

Inputs: every method in examples/methods, every stdlib plan, the grammar samples, a generated
long method (bench/check_speed.py) and seeded mutants of all of them (token and line deletions,
duplications, swaps, junk insertions, truncations), each checked with the virtual rig and
without a rig.

    python bench/front_end_digest.py > new.txt
    PYTHONPATH=/path/to/old/checkout python /path/to/old/checkout/bench/front_end_digest.py > old.txt
    diff old.txt new.txt      # must be empty

``--mutants N`` sets the number of mutants per file (default 12).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import random
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from inertest_dsl.check import check_source  # noqa: E402
from inertest_dsl.rigfile import load_rig  # noqa: E402
from inertest_dsl.source import SourceText  # noqa: E402

TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z_0-9]*|\d+(?:\.\d*)?|\"[^\"\n]*\"|#[^\n]*|.", re.S)
JUNK = list('{}()[]:,.="#±%/*^-+<>√µ°\\\n\t 0123456789abcdegksxyzKV')


def mutate(text: str, rng: random.Random) -> str:
    """One random mutation of ``text`` (the kinds of tests/unit/test_mutations.py)."""
    kind = rng.choice(["del_tok", "dup_tok", "swap_tok", "del_line", "dup_line", "swap_line",
                       "insert", "truncate"])
    if kind.endswith("_tok") or kind.endswith("_line"):
        parts = TOKEN.findall(text) if kind.endswith("_tok") else text.splitlines(keepends=True)
        if not parts:
            return text + "}"
        i = rng.randrange(len(parts))
        if kind.startswith("del"):
            del parts[i]
        elif kind.startswith("dup"):
            parts.insert(i, parts[i])
        else:
            j = rng.randrange(len(parts))
            parts[i], parts[j] = parts[j], parts[i]
        return "".join(parts)
    pos = rng.randrange(len(text) + 1)
    if kind == "truncate":
        return text[:pos]
    return text[:pos] + "".join(rng.choice(JUNK) for _ in range(rng.randint(1, 6))) + text[pos:]


def corpus(mutants: int) -> list[SourceText]:
    files = sorted((ROOT / "examples" / "methods").glob("*.itm")) + \
        sorted((ROOT / "stdlib_procedures" / "plans").glob("*.itm")) + \
        sorted((ROOT / "grammar" / "samples").rglob("*.itm"))
    out = [SourceText(str(p.relative_to(ROOT)), p.read_text("utf-8")) for p in files]
    sys.path.insert(0, str(ROOT / "bench"))
    from check_speed import generate

    out.append(SourceText("generated-2000.itm", generate(2000)))
    out.append(SourceText("generated-300.itm", generate(300)))
    rng = random.Random(20261220)
    for s in list(out):
        for k in range(mutants if s.text.count("\n") < 500 else 2):
            out.append(SourceText(f"{s.name}#m{k}", mutate(s.text, rng)))
    return out


def digest(src: SourceText, rig) -> str:
    res = check_source(src, rig)
    diags = res.sink.render()
    plan = res.plan.model_dump_json() if res.plan is not None else ""
    obs = json.dumps(res.observability, sort_keys=True, default=str) if res.observability else ""
    text = "\x00".join([diags, plan, obs]).replace(str(ROOT), "<checkout>")  # rig file paths
    h = hashlib.sha256(text.encode()).hexdigest()[:16]
    return f"{h} ok={res.ok} codes={','.join(res.sink.codes())}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mutants", type=int, default=12)
    ap.add_argument("--verbose", action="store_true", help="print the diagnostics too")
    a = ap.parse_args(argv)
    rig = load_rig(ROOT / "examples" / "rigs" / "virtual.toml")
    for src in corpus(a.mutants):
        for label, r in (("virtual", rig), ("none", None)):
            print(f"{src.name} [{label}] {digest(src, r)}")
            if a.verbose:
                print(check_source(src, r).sink.render())
    return 0


if __name__ == "__main__":
    sys.exit(main())
