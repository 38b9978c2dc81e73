#!/usr/bin/env python3
"""Checks that every relative link of README.md and docs/*.md resolves.

Usage: tools/check_links.py [ROOT]   (default: the repository this script is in)

A link [text](path) or image ![alt](path) must name an existing file or folder, relative to the
page; a fragment (#anchor, alone or after a .md path) must be a heading of that page, as GitHub
makes anchors from headings. Links to web pages (scheme://) are not followed. Prints one line
per broken link, "page:line: ...", and exits 1 if there is any. Standard library only.
"""
import os
import re
import sys

LINK_RE = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def slug(heading):
    """The anchor GitHub gives a heading."""
    h = heading.strip().lower()
    h = re.sub(r"[`*_]", "", h)
    h = re.sub(r"[^\w\- ]", "", h)
    return h.replace(" ", "-")


def lines_outside_code(path):
    """(line number, text) of the lines of a Markdown file that are not in a fenced code block."""
    fenced = False
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if line.lstrip().startswith("```"):
                fenced = not fenced
                continue
            if not fenced:
                yield n, line


def anchors(path):
    seen, out = {}, set()
    for _, line in lines_outside_code(path):
        m = re.match(r"(#+)\s+(.*)", line)
        if not m:
            continue
        s = slug(m.group(2))
        if s in seen:
            seen[s] += 1
            s = f"{s}-{seen[s]}"
        else:
            seen[s] = 0
        out.add(s)
    return out


def check(root):
    pages = [os.path.join(root, "README.md")]
    docs = os.path.join(root, "docs")
    if os.path.isdir(docs):
        pages += sorted(os.path.join(docs, f) for f in os.listdir(docs) if f.endswith(".md"))
    problems, cache = [], {}
    for page in pages:
        if not os.path.isfile(page):
            problems.append(f"{os.path.relpath(page, root)}: missing")
            continue
        for n, line in lines_outside_code(page):
            for m in LINK_RE.finditer(re.sub(r"`[^`]*`", "", line)):
                link = m.group(1)
                if re.match(r"[a-z][a-z0-9+.-]*:", link):
                    continue  # https:, mailto:
                path, _, frag = link.partition("#")
                target = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                where = f"{os.path.relpath(page, root)}:{n}"
                if not os.path.exists(target):
                    problems.append(f"{where}: '{link}' names no file ({os.path.relpath(target, root)})")
                    continue
                if frag and target.endswith(".md"):
                    if target not in cache:
                        cache[target] = anchors(target)
                    if frag not in cache[target]:
                        problems.append(f"{where}: '{link}': {os.path.relpath(target, root)} has no heading "
                                        f"with the anchor #{frag}")
    return pages, problems


def main():
    if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    pages, problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f"check_links: {len(problems)} broken link(s)", file=sys.stderr)
        return 1
    print(f"check_links: every relative link of {len(pages)} pages resolves")
    return 0


if __name__ == "__main__":
    sys.exit(main())
