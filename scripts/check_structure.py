#!/usr/bin/env python3
"""The structure of abbsim-core, checked (a CI step of scripts/test.sh):

1. **No import cycle between its files.** Every reference of a file to another module of the
   crate (`use crate::…`, `use super::…`, `self::…`, paths in code, a mod.rs's references to its
   child modules) is resolved to the file that defines the item, following `pub use`
   re-exports; the graph of files must be acyclic (Tarjan's strongly connected components).
   A file's references to its own ancestors (a submodule using the items of its parent module's
   mod.rs) are not counted: a module and its files are one room, whose mod.rs holds what they
   share; between rooms, and between the sibling files of one room, every import goes one way.
2. **Layers.** `params` imports nothing of the crate but `error`; `linalg` nothing but `error`;
   `model` nothing but `params`, `linalg` and `error`: the data does not know the model and the
   model knows no analysis.
3. **One door.** No file of abbsim-core or abbsim-sweep outside `params/`, `model/rotors/` and
   `system.rs` (whose `System::from_params` is the entry that turns a preset into matrices,
   balancers and imbalances) matches on the built-in rotor kind (`RotorKind::` with a variant).
4. **File sizes.** Prints the files over 600 lines (the guide) and fails for one over 1000.

Usage: python3 scripts/check_structure.py [--table]   (from the repository root)
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CORE = ROOT / "crates" / "abbsim-core" / "src"
SWEEP = ROOT / "crates" / "abbsim-sweep" / "src"
MAX_LINES = 1000
GUIDE_LINES = 600
LAYERS = {
    "params": {"error", "params"},
    "linalg": {"error", "linalg"},
    "model": {"error", "params", "linalg", "model"},
    "error": {"error"},
}


def module_of(path: Path) -> tuple[str, ...]:
    rel = path.relative_to(CORE).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return tuple(parts)


def strip_comments(text: str) -> str:
    """The code without comments and without inline `#[cfg(test)] mod … { … }` blocks (tests
    may use anything, and `super` inside them is the file's own module)."""
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    while True:
        m = re.search(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text)
        if not m:
            return text
        depth, j = 0, m.end() - 1
        for j in range(m.end() - 1, len(text)):
            if text[j] == "{":
                depth += 1
            elif text[j] == "}":
                depth -= 1
                if depth == 0:
                    break
        text = text[: m.start()] + text[j + 1 :]


def use_trees(text: str) -> list[str]:
    """Every path of every `use` statement, braces expanded."""
    out: list[str] = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        out.extend(expand(m.group(1).replace("\n", " ").replace(" ", "")))
    return out


def expand(tree: str) -> list[str]:
    i = tree.find("{")
    if i < 0:
        return [re.sub(r"as\w+$", "", tree)]
    prefix = tree[:i]
    depth, start, items = 0, i + 1, []
    for j in range(i, len(tree)):
        c = tree[j]
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                items.append(tree[start:j])
                break
        elif c == "," and depth == 1:
            items.append(tree[start:j])
            start = j + 1
    out = []
    for it in items:
        if it:
            out.extend(expand(prefix + it))
    return out


def main() -> int:
    files = sorted(CORE.rglob("*.rs"))
    mods = {module_of(f): f for f in files}
    texts = {f: strip_comments(f.read_text()) for f in files}
    children = {m: {c[-1] for c in mods if len(c) == len(m) + 1 and c[: len(m)] == m} for m in mods}
    # re-exports: (module, name) -> module the name comes from
    reexp: dict[tuple[tuple[str, ...], str], tuple[str, ...]] = {}

    def absolute(mod: tuple[str, ...], path: str) -> list[str] | None:
        segs = [s for s in path.split("::") if s]
        if not segs:
            return None
        cur = list(mod)
        if segs[0] == "crate":
            cur, segs = [], segs[1:]
        elif segs[0] == "self":
            segs = segs[1:]
        elif segs[0] == "super":
            while segs and segs[0] == "super":
                cur = cur[:-1]
                segs = segs[1:]
        elif segs[0] in children.get(mod, set()):
            pass
        else:
            return None
        return cur + segs

    for f in files:
        m = module_of(f)
        for p in re.findall(r"\bpub(?:\([a-z]+\))?\s+use\s+([^;]+);", texts[f]):
            for path in expand(p.replace("\n", " ").replace(" ", "")):
                a = absolute(m, path)
                if a and a[-1] not in ("*", "self"):
                    reexp[(m, a[-1])] = tuple(a[:-1])

    def resolve(segs: list[str]) -> tuple[str, ...]:
        cur: tuple[str, ...] = ()
        for i, s in enumerate(segs):
            if cur + (s,) in mods:
                cur = cur + (s,)
                continue
            seen = set()
            while (cur, s) in reexp and (cur, s) not in seen:
                seen.add((cur, s))
                src = reexp[(cur, s)]
                if src + (s,) in mods:  # a re-exported module
                    cur = src + (s,)
                    break
                cur = src
            break
        while cur not in mods and cur:
            cur = cur[:-1]
        return cur

    edges: dict[Path, set[Path]] = {f: set() for f in files}
    for f in files:
        m = module_of(f)
        text = texts[f]
        paths = use_trees(text)
        paths += re.findall(r"\b(?:crate|super|self)(?:::\w+)+", text)
        for c in children.get(m, set()):
            paths += re.findall(rf"(?<![\w:]){c}(?:::\w+)+", text)
        for path in paths:
            a = absolute(m, path)
            if a is None:
                continue
            target = resolve(a)
            tf = mods.get(target)
            ancestor = len(target) < len(m) and m[: len(target)] == target
            if tf is not None and tf != f and not ancestor:
                edges[f].add(tf)
    errors: list[str] = []
    # Tarjan
    index: dict[Path, int] = {}
    low: dict[Path, int] = {}
    stack: list[Path] = []
    on: set[Path] = set()
    sccs: list[list[Path]] = []
    counter = [0]

    def strong(v: Path) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(comp)

    sys.setrecursionlimit(10000)
    for v in files:
        if v not in index:
            strong(v)
    rel = lambda p: str(p.relative_to(ROOT))  # noqa: E731
    for comp in sccs:
        names = sorted(rel(p) for p in comp)
        errors.append(f"import cycle between {len(names)} files: " + " <-> ".join(names))
        for a in sorted(comp):
            for b in sorted(edges[a] & set(comp)):
                errors.append(f"    {rel(a)} -> {rel(b)}")
    # layers
    for f, targets in edges.items():
        top = module_of(f)[:1]
        if not top or top[0] not in LAYERS:
            continue
        for t in targets:
            tt = module_of(t)[:1]
            if tt and tt[0] not in LAYERS[top[0]]:
                errors.append(f"layer: {rel(f)} ({top[0]}) imports {rel(t)} ({tt[0]})")
    # one door
    kind = re.compile(r"RotorKind::(StodolaGreen|Jeffcott|RigidTwoPlane)")
    for base in (CORE, SWEEP):
        for f in sorted(base.rglob("*.rs")):
            r = f.relative_to(CORE) if base == CORE else None
            if r is not None and (r.parts[0] in ("params", "system.rs") or r.parts[:2] == ("model", "rotors")):
                continue
            for i, line in enumerate(f.read_text().split("\n"), 1):
                code = line.split("//")[0]
                if kind.search(code) and not is_test_line(f, i):
                    errors.append(f"rotor kind matched below the entry: {rel(f)}:{i}: {line.strip()}")
    # sizes
    sizes = sorted(((len(f.read_text().split("\n")), f) for base in (CORE, SWEEP) for f in base.rglob("*.rs")), reverse=True)
    big = [(n, f) for n, f in sizes if n > GUIDE_LINES]
    if "--table" in sys.argv:
        for n, f in sizes:
            print(f"{n:6d} {rel(f)}")
    for n, f in big:
        print(f"note: {rel(f)} has {n} lines (guide: {GUIDE_LINES})")
        if n > MAX_LINES:
            errors.append(f"size: {rel(f)} has {n} lines (at most {MAX_LINES})")
    n_edges = sum(len(v) for v in edges.values())
    if errors:
        print("\n".join(errors))
        return 1
    print(f"structure ok: {len(files)} files of abbsim-core, {n_edges} imports between them, no cycle; layers hold; no rotor-kind match below the entry")
    return 0


_test_ranges: dict[Path, list[int]] = {}


def is_test_line(f: Path, line: int) -> bool:
    """Whether `line` of `f` is inside its `#[cfg(test)] mod tests` (tests may build any rotor)."""
    if f not in _test_ranges:
        lines = f.read_text().split("\n")
        start = next((i + 1 for i, l in enumerate(lines) if l.strip() == "#[cfg(test)]" and i + 1 < len(lines) and lines[i + 1].lstrip().startswith("mod tests")), None)
        _test_ranges[f] = [start or len(lines) + 1]
    return line >= _test_ranges[f][0]


if __name__ == "__main__":
    sys.exit(main())
