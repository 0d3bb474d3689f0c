"""Convert a splashdown recording with Rerun's CLI and count what came through.

    python check_rerun.py RERUN_EXE RUN.mcap OUT.rrd

Runs `rerun mcap convert`, then `rerun rrd print -v` on the result, and prints one JSON
object {entity path: {archetype component: rows}} summed over chunks. Exits non-zero if
either command fails.
"""

import json
import re
import subprocess
import sys
from collections import defaultdict


def main(rerun, mcap, rrd):
    env = {"RERUN_ANALYTICS": "off", "PATH": "/usr/bin:/bin"}
    subprocess.run([rerun, "mcap", "convert", mcap, "-o", rrd], check=True, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    out = subprocess.run([rerun, "rrd", "print", "-v", rrd], check=True, env=env,
                         capture_output=True, text=True).stdout
    rows = defaultdict(lambda: defaultdict(int))
    chunk = re.compile(r"with (\d+) rows .* - (\S+) - data columns: \[(.*)\]")
    for line in out.splitlines():
        m = chunk.search(line)
        if not m:
            continue
        n, entity, columns = int(m.group(1)), m.group(2), m.group(3)
        for column in columns.split():
            component = column.split("@", 1)[-1]
            rows[entity][component] += n
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:4])
