#!/bin/sh
# scripts/vprbench-to-csv on .npy files made here with python3 + numpy: a good
# one converts to the expected match list, bad ones give a one-line error
# naming the file. Without python3-numpy it skips (exit 77), except under CI
# (CI set and not false/0), where it fails as tests/support/shared_data.h does.
#   vprbench_to_csv_test.sh SOURCE_DIR WORK_DIR
set -u
src="$1" work="$2"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
if ! "$py" -c "import numpy" 2>/dev/null; then
  case "${CI:-}" in
    ""|false|0) echo "skipped: python3 with numpy is missing"; exit 77 ;;
    *) echo "CI is set but python3-numpy is missing"; exit 1 ;;
  esac
fi
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
conv="$py $src/scripts/vprbench-to-csv"
fails=0
check() {  # check NAME CONDITION...
  name="$1"; shift
  if "$@"; then :; else echo "FAILED: $name"; fails=$((fails + 1)); fi
}
"$py" - <<'PY' || exit 1
import numpy as np
rows = [[0, [2, 1]], [1, np.array([0])], [2, []], [3, 4], [np.int64(4), [np.int32(3), 3.0]]]
gt = np.empty(len(rows), dtype=object)
gt[:] = [np.array(r, dtype=object) for r in rows]
np.save("gt.npy", gt, allow_pickle=True)
bad = np.empty(2, dtype=object)
bad[:] = [np.array([0, [1]], dtype=object), np.array([1, ["x"]], dtype=object)]
np.save("bad_ref.npy", bad, allow_pickle=True)
np.save("neg.npy", np.array([[0, -1]]), allow_pickle=True)
np.save("flat.npy", np.arange(3), allow_pickle=True)
PY
$conv gt.npy out.csv >conv.out 2>&1
check "good file converts" [ $? -eq 0 ]
printf 'query,ref,hard\n0,1,1\n0,2,1\n1,0,1\n3,4,1\n4,3,1\n' >expected.csv
check "pairs sorted, one per row, hard=1" cmp -s out.csv expected.csv
check "summary" grep -q "out.csv: 5 pairs of 5 queries" conv.out
expect_error() {  # expect_error NAME STATUS TEXT ARGS...
  name="$1" status="$2" text="$3"; shift 3
  $conv "$@" >err.out 2>&1
  got=$?
  check "$name: exit $status (got $got)" [ "$got" -eq "$status" ]
  check "$name: message '$text'" grep -qF "$text" err.out
  check "$name: one line" [ "$(wc -l <err.out)" -eq 1 ]
}
expect_error "bad ref" 1 "bad_ref.npy: row 1: ref 0: 'x' is not an integer index" bad_ref.npy x.csv
expect_error "negative" 1 "neg.npy: row 0: ref: index -1 is negative" neg.npy x.csv
expect_error "not rows" 1 "flat.npy: row 0: expected [query_index, [ref_index, ...]]" flat.npy x.csv
printf 'not numpy' >junk.npy
expect_error "junk" 1 "junk.npy: not a readable .npy file" junk.npy x.csv
expect_error "absent" 1 "absent.npy: no such file" absent.npy x.csv
expect_error "usage" 2 "usage: vprbench-to-csv IN.npy OUT.csv" gt.npy
check "no output on error" [ ! -e x.csv ]
[ "$fails" -eq 0 ] && echo "vprbench-to-csv: all checks passed"
exit "$fails"
