#!/usr/bin/env python3
"""Checks every confidence interval of README.md and docs/*.md that lists its per-seed values.

Usage: tools/check_cis.py [ROOT]   (default: the repository this script is in)

A result written as "M ± H [L, U] (v1, v2, ...)" (docs/results.md's form: the mean, the 95 %
half-width, the interval, then the seeds' values, each perhaps followed by a bracketed note such
as the checkpoint) must agree with those values: M their mean, H = t(0.975, n-1) * s / sqrt(n)
with s the sample standard deviation (Student t, n = 2..10 seeds), L = M - H and U = M + H, each to
the rounding shown. Prints one line per mismatch, "page:line: ...", and exits 1 if there is any.
Standard library only.
"""
import math
import os
import re
import sys

# t(0.975, df) for df = 1 .. 9
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}
NUM = r"[−-]?\d[\d,]*(?:\.\d+)?"
VALUE = NUM + r"(?: \([^()]*\))?"
CI_RE = re.compile(r"(" + NUM + r") ± (" + NUM + r") \[(" + NUM + r"), (" + NUM + r")\]\**"
                   r" \((" + VALUE + r"(?:, " + VALUE + r")+)\)")


def number(text):
    return float(text.replace(",", "").replace("−", "-"))


def decimals(text):
    return len(text.split(".")[1]) if "." in text else 0


def check(text):
    """The mismatches of one line, and how many CIs it holds."""
    out = []
    found = 0
    for m in CI_RE.finditer(text):
        values = [number(re.match(NUM, v).group(0)) for v in re.split(r", (?![^()]*\))", m.group(5))]
        n = len(values)
        if n - 1 not in T975:
            continue
        found += 1
        mean = sum(values) / n
        sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
        half = T975[n - 1] * sd / math.sqrt(n)
        shown = [m.group(i) for i in range(1, 5)]
        want = [mean, half, mean - half, mean + half]
        for s, w, what in zip(shown, want, ("mean", "half-width", "lower end", "upper end")):
            # the rounding shown, plus what the table's 3-decimal t leaves
            tol = 0.5 * 10 ** -decimals(s) + 1e-3 * abs(half) + 1e-9
            if abs(number(s) - w) > tol:
                out.append(f"'{m.group(0)}': {what} {s}, but {n} values give {w:,.{decimals(s)}f}")
                break
    return out, found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    pages = [os.path.join(root, "README.md")]
    docs = os.path.join(root, "docs")
    pages += sorted(os.path.join(docs, p) for p in os.listdir(docs) if p.endswith(".md"))
    bad = checked = 0
    for page in pages:
        with open(page, encoding="utf-8") as f:
            for i, line in enumerate(f, 1):
                msgs, found = check(line)
                checked += found
                for msg in msgs:
                    print(f"{os.path.relpath(page, root)}:{i}: {msg}")
                    bad += 1
    if bad:
        return 1
    print(f"check_cis: the {checked} CIs of {len(pages)} pages that list their seeds' values agree "
          "with them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
