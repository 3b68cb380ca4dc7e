#!/usr/bin/env python3
"""Checks every #include under src/ against the layer graph in cmake/layers.txt.

A module may include its own headers, those of the modules below it (the
transitive closure of the graph) and the public headers (raycast/...) that
belong to those modules. Anything else -- an upward include, a sideways one,
an unknown module -- is reported as FILE:LINE and the exit status is 1.

  scripts/check_layers.py [--root DIR] [--layers FILE]
"""
import argparse
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')


def read_layers(path):
    uses, public = {}, {}
    for number, raw in enumerate(path.read_text().splitlines(), 1):
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        name, sep, rest = line.partition(':')
        if not sep:
            sys.exit(f"{path}:{number}: expected 'module: uses...'")
        name = name.strip()
        if name.startswith('@'):
            public[name[1:]] = rest.strip()
        else:
            uses[name] = rest.split()
    for name, below in uses.items():
        for b in below:
            if b not in uses:
                sys.exit(f"{path}: module '{name}' uses unknown module '{b}'")
    for header, module in public.items():
        if module not in uses:
            sys.exit(f"{path}: header '{header}' belongs to unknown module '{module}'")
    return uses, public


def closure(uses):
    allowed = {}

    def visit(m, seen):
        if m in allowed:
            return allowed[m]
        if m in seen:
            sys.exit(f"layers: the graph has a cycle through '{m}'")
        seen.add(m)
        result = {m}
        for b in uses[m]:
            result |= visit(b, seen)
        allowed[m] = result
        return result

    for m in uses:
        visit(m, set())
    return allowed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = pathlib.Path(__file__).resolve().parent.parent
    parser.add_argument('--root', type=pathlib.Path, default=here)
    parser.add_argument('--layers', type=pathlib.Path)
    args = parser.parse_args()
    root = args.root
    uses, public = read_layers(args.layers or root / 'cmake' / 'layers.txt')
    allowed = closure(uses)
    problems = []
    src = root / 'src'
    for path in sorted(src.rglob('*')):
        if path.suffix not in ('.hpp', '.cpp', '.h', '.inc') or not path.is_file():
            continue
        module = path.relative_to(src).parts[0]
        if module not in uses:
            problems.append(f"{path.relative_to(root)}: module '{module}' is not in the layer graph (cmake/layers.txt)")
            continue
        for number, line in enumerate(path.read_text(errors='replace').splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if target in public:
                owner = public[target]
            elif '/' in target:
                owner = target.split('/', 1)[0]
                if owner == 'raycast':
                    problems.append(f"{path.relative_to(root)}:{number}: '{target}' is not a known public header")
                    continue
                if owner not in uses:
                    continue  # a path relative to this file's folder, not a module
            else:
                continue  # same folder
            if owner not in allowed[module]:
                problems.append(f"{path.relative_to(root)}:{number}: {module} may not include {target} "
                                f"({owner} is not below {module} in cmake/layers.txt)")
    for p in problems:
        print(f"layers: error: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
