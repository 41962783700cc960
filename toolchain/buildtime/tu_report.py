#!/usr/bin/env python3
"""Summarise a tu_time.sh log: totals, and the translation units that cost the most CPU and
memory.   tu_report.py LOG [--top N] [--strip PREFIX]"""
import argparse
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--strip", default="")
    a = ap.parse_args()
    rows = []
    with open(a.log) as f:
        for line in f:
            p = line.split(None, 5)
            if len(p) != 6:
                continue
            try:
                wall, user, sys_s, rss, rc = float(p[0]), float(p[1]), float(p[2]), int(p[3]), int(p[4])
            except ValueError:
                continue
            out = p[5].strip()
            if a.strip and out.startswith(a.strip):
                out = out[len(a.strip):]
            rows.append((user + sys_s, wall, rss, rc, out))
    if not rows:
        print("tu_report: no entries in " + a.log)
        return 1
    cpu = sum(r[0] for r in rows)
    print("%d compiler calls, CPU %.0f s (%.1f min), sum of wall %.0f s, peak RSS max %.0f MiB, failed %d"
          % (len(rows), cpu, cpu / 60, sum(r[1] for r in rows), max(r[2] for r in rows) / 1024,
             sum(1 for r in rows if r[3] != 0)))
    print("\n| CPU s | share | peak MiB | output |\n|---:|---:|---:|---|")
    for r in sorted(rows, reverse=True)[: a.top]:
        print("| %.1f | %.1f %% | %.0f | %s |" % (r[0], 100 * r[0] / cpu, r[2] / 1024, r[4]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
