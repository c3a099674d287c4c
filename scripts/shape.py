#!/usr/bin/env python3
"""shape.py - the tree's shape rules, checked: file and function lengths, floors, exports.

  scripts/shape.py            print every breach and the counts; exit 1 on a breach
  scripts/shape.py --list     also list the 20 longest functions and the export candidates
  scripts/shape.py --root DIR check the tree at DIR (tests/scripts/shape_fixture.sh)

Rules (docs/architecture.md):
  - no source file (core params results batch optimize report app) exceeds 1000 lines
  - no function exceeds 100 lines
  - a folder includes only its own floor and lower ones:
      core < params < results < batch < optimize < report < app
  - no header includes a file that (directly or not) includes it back
  - a function defined without `static` is used outside its own .c/.h pair (tests count)

Functions are found by brace matching on the code with comments, strings and
preprocessor lines blanked: a `{` at file scope after `name(...)` opens one. A
macro whose body says `static` (#define RC_AI_ static inline ...) makes the
functions it heads static; a use in another file counts only outside comments
and strings; an include without a folder ("rc_x.h") means the includer's folder.
"""
import os
import re
import sys

FLOORS = ["core", "params", "results", "batch", "optimize", "report", "app"]
MAX_FILE = 1000
MAX_FUNC = 100
ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
# macros whose body says static (filled by main before functions() runs)
STATIC_MACROS = set()


def sources(folders):
    out = []
    for d in folders:
        base = os.path.join(ROOT, d)
        for dirpath, _, files in os.walk(base):
            for f in sorted(files):
                if f.endswith((".c", ".h")):
                    out.append(os.path.relpath(os.path.join(dirpath, f), ROOT))
    return sorted(out)


def strip_code(text):
    """text with comments, strings and char literals blanked (newlines kept)"""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c + re.sub(r"[^\n]", " ", text[i + 1:j - 1]) + c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def function_name(head):
    """the match of the name before the parameter list that ends head, or None:
    the last balanced (...) of head, skipping __attribute__((...)) after it, so
    that a macro call before the function (X(LIST) static int f(void)) is not
    taken for its name"""
    end = len(head.rstrip())
    while end > 0 and head[end - 1] == ")":
        depth, k = 0, end - 1
        while k >= 0:
            depth += {")": 1, "(": -1}.get(head[k], 0)
            if depth == 0:
                break
            k -= 1
        if k < 0:
            return None
        m = re.search(r"([A-Za-z_]\w*)\s*$", head[:k])
        if not m:
            return None
        if m.group(1) != "__attribute__":
            return m
        end = len(head[:m.start()].rstrip())
    return None


def functions(path):
    """(name, first line, last line, is_static) of every function defined in path"""
    code = strip_code(open(os.path.join(ROOT, path), encoding="utf-8").read())
    # preprocessor lines do not take part in the brace count
    lines = code.split("\n")
    cont = False
    for k, ln in enumerate(lines):
        if cont or ln.lstrip().startswith("#"):
            cont = ln.endswith("\\")
            lines[k] = ""
    code = "\n".join(lines)
    found, depth, chunk_start, line = [], 0, 0, 1
    open_line = None
    for pos, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c == "{":
            if depth == 0:
                head = code[chunk_start:pos]
                open_line = None
                m = function_name(head)
                if m and "=" not in head[:m.start()] and not re.match(
                        r"\s*(typedef|struct|enum|union)\b", head):
                    name_pos = chunk_start + m.start(1)
                    open_line = code.count("\n", 0, name_pos) + 1
                    words = set(re.findall(r"\w+", head[:m.start()]))
                    found.append([m.group(1), open_line, None,
                                  "static" in words or bool(words & STATIC_MACROS)])
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                if open_line is not None and found and found[-1][2] is None:
                    found[-1][2] = line
                chunk_start = pos + 1
        elif c == ";" and depth == 0:
            chunk_start = pos + 1
    return [tuple(f) for f in found if f[2] is not None]


def static_macros(files):
    """names of the object-like macros whose body says static"""
    out = set()
    for f in files:
        for ln in open(os.path.join(ROOT, f), encoding="utf-8"):
            m = re.match(r"\s*#\s*define\s+(\w+)\s+(.*)", ln)
            if m and re.search(r"\bstatic\b", m.group(2)):
                out.add(m.group(1))
    return out


def main():
    global ROOT
    listing = "--list" in sys.argv
    if "--root" in sys.argv:
        k = sys.argv.index("--root")
        if k + 1 >= len(sys.argv):
            print("shape.py: --root takes a directory", file=sys.stderr)
            return 2
        ROOT = os.path.abspath(sys.argv[k + 1])
    files = sources(FLOORS)
    if not files:
        print(f"shape.py: no sources under {ROOT}", file=sys.stderr)
        return 2
    STATIC_MACROS.update(static_macros(files))
    breaches = []
    # file lengths
    for f in files:
        n = sum(1 for _ in open(os.path.join(ROOT, f), encoding="utf-8"))
        if n > MAX_FILE:
            breaches.append(f"file {f}: {n} lines (> {MAX_FILE})")
    # function lengths
    allfuncs = []
    for f in files:
        if f.endswith(".c") or f.endswith(".h"):
            for name, a, b, st in functions(f):
                allfuncs.append((b - a + 1, name, f, a, st))
    for n, name, f, a, _ in sorted(allfuncs, reverse=True):
        if n > MAX_FUNC:
            breaches.append(f"function {name} ({f}:{a}): {n} lines (> {MAX_FUNC})")
    # floors and include cycles
    inc = {}
    for f in files:
        floor = FLOORS.index(f.split("/")[0])
        inc[f] = []
        for k, ln in enumerate(open(os.path.join(ROOT, f), encoding="utf-8"), 1):
            m = re.match(r'\s*#\s*include\s+"(\w+)/([^"]+)"', ln)
            if not m:
                # a header beside the includer
                m2 = re.match(r'\s*#\s*include\s+"([^"/]+)"', ln)
                if m2:
                    inc[f].append(f.split("/")[0] + "/" + m2.group(1))
                continue
            target = m.group(1) + "/" + m.group(2)
            inc[f].append(target)
            if m.group(1) in FLOORS and FLOORS.index(m.group(1)) > floor:
                breaches.append(f"floor {f}:{k}: includes {target} (a higher floor)")

    def reaches(a, b, seen):
        for t in inc.get(a, []):
            if t == b:
                return True
            if t not in seen:
                seen.add(t)
                if reaches(t, b, seen):
                    return True
        return False

    for f in files:
        for t in inc[f]:
            if reaches(t, f, set()):
                breaches.append(f"cycle {f} includes {t}, which includes it back")
    # exported functions used only in their own pair
    texts = {}
    for f in sources(FLOORS + ["tests", "fuzz"]):
        texts[f] = strip_code(open(os.path.join(ROOT, f), encoding="utf-8").read())
    candidates = []
    for n, name, f, a, st in allfuncs:
        if st or not f.endswith(".c") or name == "main":
            continue
        own = {f, f[:-2] + ".h"}
        pat = re.compile(r"\b" + re.escape(name) + r"\b")
        if not any(pat.search(t) for g, t in texts.items() if g not in own):
            candidates.append(f"export {name} ({f}:{a}) is used only in its own file")
    breaches += candidates
    for b in breaches:
        print(b)
    longest = sorted(allfuncs, reverse=True)
    print(f"shape: {len(files)} files, {len(allfuncs)} functions; longest "
          f"{longest[0][1]} {longest[0][0]} lines; {sum(1 for x in allfuncs if x[0] > 80)} over 80,"
          f" {sum(1 for x in allfuncs if x[0] > MAX_FUNC)} over {MAX_FUNC}; "
          f"{len(candidates)} export candidates; {len(breaches)} breaches")
    if listing:
        for n, name, f, a, _ in longest[:20]:
            print(f"  {n:4d} {name} {f}:{a}")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main())
