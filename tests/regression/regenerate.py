"""Re-run the regression replays and rewrite their golden files, after an intended change.

    python tests/regression/regenerate.py [--only NAME]

Replays each bag of tests/regression/bags/ through the installed graph (build first:
scripts/setup.sh), prints what changed in the key metrics against the old golden file
('-' old, '+' new, within the same tolerances as tests/test_regression.py) and writes the
new one. Review the printed diff, and the files' diff, before committing them.
"""

from __future__ import annotations

import argparse

import _workspace  # noqa: F401  (scripts/ and tests/ on sys.path, DDS isolated)
from make_bags import BAGS, bag_named
from replay import (
    MAX_LAG_S,
    compare,
    golden_path,
    key_metrics,
    load_golden,
    replay,
    replay_note,
    write_golden,
)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--only', metavar='NAME',
                        help=f'this bag only: {", ".join(b.name for b in BAGS)}')
    args = parser.parse_args()
    bags = [bag_named(args.only)] if args.only else list(BAGS)
    failed = []
    for bag in bags:
        recording = replay(bag.path)
        print(replay_note(recording))
        if recording.max_lag_s > MAX_LAG_S:
            print(f'  not written: the clock ran ahead of the estimates by more than '
                  f'{MAX_LAG_S:g} s, so the controller saw stale estimates')
            failed.append(bag.name)
            continue
        metrics = key_metrics(recording)
        if golden_path(bag.name).is_file():
            differences = compare(load_golden(bag.name), metrics)
            print('\n'.join(f'  {line}' for line in differences) if differences
                  else '  key metrics unchanged (within the tolerances)')
        else:
            print('  new golden file')
        print(f'  wrote {write_golden(bag.name, metrics)}')
    if failed:
        print(f'not regenerated: {", ".join(failed)}')
    return 1 if failed else 0


if __name__ == '__main__':
    raise SystemExit(main())
