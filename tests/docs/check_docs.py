#!/usr/bin/env python3
"""The docs stand on their own: every relative link and image in README.md and docs/*.md
resolves inside the repository (for file.md#anchor, the anchor is a heading of that file,
by GitHub's slug rules), no doc points outside the repository, and every executable that a
code block of README.md names exists in the build and answers --help with exit 0.

    check_docs.py SOURCE_DIR BUILD_DIR

Prints one line per problem and a summary; exit 0 when there is none, 1 otherwise, 2 on
bad arguments. http(s) and mailto links are not followed. Standard library only.
"""
import os
import re
import subprocess
import sys
import unicodedata

FENCE = re.compile(r"^\s*(```|~~~)")
INLINE_CODE = re.compile(r"`+[^`]*`+")
# [text](target "title") and ![alt](target); the target ends at whitespace or ')'.
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$")
HTML_SRC = re.compile(r"<(?:img|a)\s[^>]*(?:src|href)=\"([^\"]+)\"", re.IGNORECASE)
HEADING = re.compile(r"^\s{0,3}(#{1,6})\s+(.*?)\s*#*\s*$")
OUTSIDE = re.compile(r"\.\./shared|/work/")
EXTERNAL = ("http://", "https://", "mailto:")


def prose_lines(text):
    """(line number, line) outside fenced code blocks."""
    fenced = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line


def code_blocks(text):
    """The lines inside fenced code blocks."""
    fenced = False
    for line in text.splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif fenced:
            yield line


def slug(heading):
    """GitHub's anchor for a heading: the rendered text, lower case, without punctuation
    other than '-' and '_' (letters, marks and digits of any script stay), spaces as '-'."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link renders as its text
    text = re.sub(r"<[^>]+>", "", text).lower()
    kept = []
    for ch in text:
        category = unicodedata.category(ch)
        if ch in " -" or category[0] in "LMN" or category == "Pc":
            kept.append(ch)
    return "".join(kept).replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        seen = {}
        found = set()
        with open(path, encoding="utf-8") as f:
            for _, line in prose_lines(f.read()):
                m = HEADING.match(line)
                if not m:
                    continue
                base = slug(m.group(2))
                n = seen.get(base, 0)
                seen[base] = n + 1
                found.add(base if n == 0 else f"{base}-{n}")
        cache[path] = found
    return cache[path]


def check_links(source, doc, problems):
    checked = 0
    with open(doc, encoding="utf-8") as f:
        text = f.read()
    where = os.path.relpath(doc, source)
    for number, line in prose_lines(text):
        if OUTSIDE.search(line):
            problems.append(f"{where}:{number}: points outside the repository: {line.strip()}")
        bare = INLINE_CODE.sub("", line)
        targets = LINK.findall(bare) + HTML_SRC.findall(bare)
        m = REFERENCE.match(bare)
        if m:
            targets.append(m.group(1))
        for target in targets:
            if target.startswith(EXTERNAL):
                continue
            checked += 1
            file_part, _, anchor = target.partition("#")
            if file_part.startswith("/"):
                problems.append(f"{where}:{number}: absolute path {target}")
                continue
            resolved = os.path.normpath(os.path.join(os.path.dirname(doc), file_part)) if file_part else doc
            if os.path.relpath(resolved, source).startswith(".."):
                problems.append(f"{where}:{number}: {target} leaves the repository")
                continue
            if not os.path.exists(resolved):
                problems.append(f"{where}:{number}: {target}: no such file {os.path.relpath(resolved, source)}")
                continue
            if anchor and resolved.endswith(".md") and anchor not in anchors(resolved):
                problems.append(f"{where}:{number}: {target}: no heading with anchor #{anchor} in "
                                f"{os.path.relpath(resolved, source)}")
    return checked


def find_in_build(build, name):
    for folder, dirs, files in os.walk(build):
        dirs[:] = [d for d in dirs if d != "CMakeFiles"]
        if name in files:
            return os.path.join(folder, name)
    return None


def check_executables(source, build, readme, problems):
    """Executables: build/<path>, and bare ddmr-* / bench_* names, in README's code blocks.
    Scripts of the repository named there (deploy/..., tools/..., bench/...) must exist."""
    with open(readme, encoding="utf-8") as f:
        lines = list(code_blocks(f.read()))
    executables, scripts = {}, set()
    for line in lines:
        command = line.split("#", 1)[0]
        for token in re.findall(r"[\w./-]+", command):
            if token.startswith("build/"):
                executables[token] = os.path.join(build, token[len("build/"):])
            elif re.fullmatch(r"(ddmr-[a-z]+|bench_[a-z_]+)", token):
                executables.setdefault(token, find_in_build(build, token))
            elif re.fullmatch(r"(deploy|tools|bench|tests)/[\w./-]+\.(sh|py|yml|yaml)", token):
                scripts.add(token)
    for script in sorted(scripts):
        if not os.path.isfile(os.path.join(source, script)):
            problems.append(f"README.md: code block names {script}, which does not exist")
    for name, path in sorted(executables.items()):
        if path is None or not os.path.isfile(path) or not os.access(path, os.X_OK):
            problems.append(f"README.md: code block names {name}, which the build does not have")
            continue
        try:
            run = subprocess.run([path, "--help"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 timeout=20, text=True)
        except subprocess.TimeoutExpired:
            problems.append(f"README.md: {name} --help did not return within 20 s")
            continue
        if run.returncode != 0:
            problems.append(f"README.md: {name} --help exits {run.returncode}: {run.stderr.strip()[:200]}")
    return len(executables), len(scripts)


def main(argv):
    if len(argv) != 3:
        print("usage: check_docs.py SOURCE_DIR BUILD_DIR", file=sys.stderr)
        return 2
    source, build = (os.path.abspath(a) for a in argv[1:])
    readme = os.path.join(source, "README.md")
    docs_dir = os.path.join(source, "docs")
    if not os.path.isfile(readme):
        print(f"check_docs.py: no README.md in {source}", file=sys.stderr)
        return 2
    docs = [readme] + sorted(os.path.join(docs_dir, n) for n in os.listdir(docs_dir) if n.endswith(".md")) \
        if os.path.isdir(docs_dir) else [readme]
    problems = []
    links = sum(check_links(source, doc, problems) for doc in docs)
    executables, scripts = check_executables(source, build, readme, problems)
    for p in problems:
        print(p)
    print(f"{len(docs)} documents, {links} relative links, {executables} executables, {scripts} scripts: "
          f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
