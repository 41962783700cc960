#!/usr/bin/env python3
"""Worst-case stack depth of a target image from GCC's -fcallgraph-info=su output.

usage: stack_report.py <image.elf> <nm> <out.txt> <image.map> <link-dir>

Reads the .ci files (VCG call graphs with per-function static frame sizes) of exactly the
objects the linker map lists for this image (archive members included), keeps the functions
the ELF actually contains (nm), and computes from the
entry points (Reset_Handler, and every exception handler) the deepest call path.
What it cannot see is reported, not hidden:
  - indirect calls (virtual HAL methods, function pointers): bounded by adding, once per
    indirect hop on a path, the deepest path starting at any function of the image that
    could be an indirect target (every function: conservative);
  - callees without frame information (newlib/libgcc objects compiled without -fstack-usage):
    listed with the path that reaches them; their frames are not included;
  - recursion: reported as unbounded.
"""
import collections
import os
import re
import subprocess
import sys


def ci_files(map_path, link_dir):
    """The .ci file of every object file the linker map names."""
    objs, archives = set(), collections.defaultdict(set)
    with open(map_path, errors='replace') as fh:
        for line in fh:
            for a, member in re.findall(r'(\S+\.a)\(([^)]+\.obj)\)', line):
                archives[os.path.normpath(os.path.join(link_dir, a))].add(member)
            for o in re.findall(r'(?:^|\s)([^\s()]+\.obj)(?=\s|$)', line):
                objs.add(os.path.normpath(os.path.join(link_dir, o)))
    out = set()
    for o in objs:
        ci = o[:-len('.obj')] + '.ci'
        if os.path.exists(ci):
            out.add(ci)
    for a, members in archives.items():
        wanted = {m[:-len('.obj')] + '.ci' for m in members}
        for root, _, files in os.walk(os.path.dirname(a)):
            for f in files:
                if f in wanted:
                    out.add(os.path.join(root, f))
    return sorted(out)


def parse_ci(files):
    frames, edges, names, dynamic = {}, collections.defaultdict(set), {}, set()
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for path in files:
        with open(path, errors='replace') as fh:
            for line in fh:
                m = node_re.search(line)
                if m:
                    title, label = m.groups()
                    parts = label.split('\\n')
                    sm = re.search(r'(\d+) bytes \((static|dynamic[^)]*)\)', label)
                    if sm:
                        frames[title] = max(frames.get(title, 0), int(sm.group(1)))
                        if sm.group(2) != 'static':
                            dynamic.add(title)
                        names[title] = parts[0]
                    continue
                m = edge_re.search(line)
                if m:
                    edges[m.group(1)].add(m.group(2))
    return frames, edges, names, dynamic


def main():
    elf, nm, out, map_path, link_dir = sys.argv[1:6]
    syms = set()
    for line in subprocess.run([nm, elf], capture_output=True, text=True, check=True).stdout.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[1] in 'TtWw':
            syms.add(parts[2])
    files = ci_files(map_path, link_dir)
    frames, edges, names, dynamic = parse_ci(files)
    # Local (static/anonymous-namespace) functions are titled 'file:symbol'.
    frames = {k: v for k, v in frames.items() if k in syms or k.rsplit(':', 1)[-1] in syms}

    memo, unknown, recursive = {}, set(), set()
    INDIRECT = '__indirect_call'

    def depth(fn, stack):
        """(bytes, path, indirect_hops) of the deepest direct path from fn."""
        if fn in memo:
            return memo[fn]
        if fn in stack:
            recursive.add(fn)
            return (0, [fn + ' (recursion)'], 0)
        if fn not in frames:
            # Complete-object constructors/destructors (C1/D1) are aliases of C2/D2.
            alias = fn.replace('C1E', 'C2E').replace('D1E', 'D2E')
            if alias in frames:
                return depth(alias, stack)
        if fn not in frames:
            if fn != INDIRECT:
                unknown.add(fn.rsplit(':', 1)[-1])
            return (0, [fn], 1 if fn == INDIRECT else 0)
        stack.add(fn)
        best = (0, [], 0)
        for callee in sorted(edges.get(fn, ())):
            d = depth(callee, stack)
            if (d[0], d[2]) > (best[0], best[2]):
                best = d
        stack.discard(fn)
        r = (frames[fn] + best[0], [fn] + best[1], best[2])
        memo[fn] = r
        return r

    roots = [r for r in ('Reset_Handler', 'HardFault_Handler', 'SysTick_Handler', 'Default_Handler') if r in frames]
    results = {r: depth(r, set()) for r in roots}
    any_fn = max((depth(f, set()) for f in frames), key=lambda d: d[0], default=(0, [], 0))
    lines = [f'stack report for {os.path.basename(elf)} (frames from -fcallgraph-info=su, {len(files)} objects)', '']
    worst_total = 0
    for r, (b, path, hops) in results.items():
        bound = b + hops * any_fn[0]
        worst_total = max(worst_total, bound)
        lines.append(f'{r}: direct path {b} B, indirect hops on that path {hops}, bound {bound} B')
        lines.append('  path: ' + ' -> '.join(names.get(p, p) for p in path))
    lines.append('')
    lines.append(f'deepest path from any function (used per indirect hop): {any_fn[0]} B via '
                 + ' -> '.join(names.get(p, p) for p in any_fn[1]))
    lines.append(f'worst-case bound (main thread + one exception frame of 104 B with FP context): {worst_total + 104} B')
    if dynamic & set(frames):
        lines.append('functions with dynamic frames (bounded by GCC): ' + ', '.join(sorted(names.get(d, d) for d in dynamic & set(frames))))
    if unknown:
        lines.append('callees without frame info (library code, not included): ' + ', '.join(sorted(unknown)))
    if recursive:
        lines.append('RECURSION (unbounded): ' + ', '.join(sorted(recursive)))
    top = sorted(frames.items(), key=lambda kv: -kv[1])[:10]
    lines.append('')
    lines.append('largest frames:')
    for k, v in top:
        lines.append(f'  {v:6d} B  {names.get(k, k)}')
    with open(out, 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
    print(f'stack: {os.path.basename(elf)} worst-case bound {worst_total + 104} B -> {out}')


if __name__ == '__main__':
    main()
