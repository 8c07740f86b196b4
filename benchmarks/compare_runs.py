"""Compare the outputs of two workflow runs file by file (logs, benchmarks, report excluded).

    python benchmarks/compare_runs.py RUN_A RUN_B

Prints the number of identical files, then each file that differs: for Parquet files
whether the table data are equal and which `vpce` metadata keys were added or changed,
so that a change confined to metadata is told apart from a change of results. Used to
show that the layout redesign left the smoke outputs byte-identical.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import pyarrow.parquet as pq


def output_files(run: Path) -> dict[str, Path]:
    results = run / "results"
    return {
        path.relative_to(results).as_posix(): path
        for path in sorted(results.rglob("*"))
        if path.is_file()
        and not {"logs", "benchmarks"} & set(path.relative_to(results).parts)
        and path.name != "report.html"
    }


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def describe(a: Path, b: Path) -> str:
    if a.suffix != ".parquet":
        return "bytes differ"
    table_a, table_b = pq.read_table(a), pq.read_table(b)
    same_data = table_a.replace_schema_metadata(None).equals(table_b.replace_schema_metadata(None))
    meta_a = json.loads((table_a.schema.metadata or {}).get(b"vpce", b"{}"))
    meta_b = json.loads((table_b.schema.metadata or {}).get(b"vpce", b"{}"))
    added = sorted(set(meta_b) - set(meta_a))
    changed = sorted(k for k in meta_a if k in meta_b and meta_a[k] != meta_b[k])
    return f"data {'equal' if same_data else 'DIFFER'}; metadata added {added}, changed {changed}"


def main(first: str, second: str) -> int:
    a, b = output_files(Path(first)), output_files(Path(second))
    only = sorted(set(a) ^ set(b))
    common = sorted(set(a) & set(b))
    different = [name for name in common if digest(a[name]) != digest(b[name])]
    print(f"{len(common) - len(different)} of {len(common)} common files byte-identical; {len(only)} in one run only")
    for name in only:
        print(f"  only in {'first' if name in a else 'second'}: {name}")
    for name in different:
        print(f"  {name}: {describe(a[name], b[name])}")
    return 0 if not different and not only else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
