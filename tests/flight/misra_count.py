#!/usr/bin/env python3
"""flight_cppcheck's MISRA half (tests/flight/cppcheck.sh): compares cppcheck's MISRA C:2012 findings
with the deviation list.

    misra_count.py DEVIATIONS FLIGHT_DIR FINDINGS...

FINDINGS are files of cppcheck --addon output written with --template='{file}:{line}:{column}:{id}',
one per configuration (SDF_REAL=double, float). A finding is the triple (rule, file, line), file
relative to FLIGHT_DIR; the count of a (rule, file) is the number of its distinct lines over all the
configurations (cppcheck reports a rule at most once per line). Fails, naming the first
offender, when a count exceeds the listed one (a new finding), when a listed entry has fewer
findings than listed (the list must stay true: lower it), or on any finding that is not MISRA.

DEVIATIONS: one entry per line, `RULE FILE COUNT REASON...` (FILE relative to FLIGHT_DIR); `#`
starts a comment line; an entry may be listed once.
Exit 0 when the findings match the list, 1 otherwise, 2 on a malformed list.
"""
import os
import sys


def main(argv):
    if len(argv) < 4:
        print("usage: misra_count.py DEVIATIONS FLIGHT_DIR FINDINGS...", file=sys.stderr)
        return 2
    deviations, flight = argv[1], os.path.realpath(argv[2])
    listed = {}
    with open(deviations, encoding="utf-8") as f:
        for n, raw in enumerate(f, 1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            fields = line.split(None, 3)
            if len(fields) < 4 or not fields[2].isdigit():
                print(f"misra: {deviations}:{n}: not `RULE FILE COUNT REASON`: {line}")
                return 2
            key = (fields[0], fields[1])
            if key in listed:
                print(f"misra: {deviations}:{n}: rule {key[0]} in {key[1]} listed twice")
                return 2
            listed[key] = int(fields[2])
    found = {}
    for path in argv[3:]:
        with open(path, encoding="utf-8") as f:
            for raw in f:
                line = raw.strip()
                if not line:
                    continue
                parts = line.rsplit(":", 3)
                if len(parts) != 4 or not parts[3].startswith("misra-c2012-"):
                    print(f"misra: FAIL: not a MISRA finding: {line}")
                    return 1
                name = os.path.relpath(os.path.realpath(parts[0]), flight)
                found.setdefault((parts[3][len("misra-c2012-"):], name), set()).add(parts[1])
    status = 0
    for key in sorted(set(found) | set(listed)):
        have, want = len(found.get(key, ())), listed.get(key, 0)
        if have > want:
            lines = ",".join(sorted(found[key], key=int))
            print(f"misra: FAIL: rule {key[0]} in {key[1]}: {have} findings, {want} listed "
                  f"(lines {lines}): fix the new one or list it in {os.path.basename(deviations)}")
            status = 1
        elif have < want:
            print(f"misra: FAIL: rule {key[0]} in {key[1]}: {have} findings, {want} listed: "
                  f"lower its count in {os.path.basename(deviations)}")
            status = 1
    if status == 0:
        total = sum(len(v) for v in found.values())
        print(f"misra: {total} findings in {len(found)} (rule, file) entries, all listed in "
              f"{os.path.basename(deviations)}")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
