#!/usr/bin/env bash
# The docs checker can fail: on a small repository made here, a broken link, a missing
# anchor, a missing image, an absolute path, a link out of the repository, a pointer to
# ../shared and an executable without --help are each reported, and the fixed repository
# passes.   test_check_docs.sh PYTHON CHECKER
set -uo pipefail
python="$1" checker="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
check() {  # check DESCRIPTION COMMAND...
  if "${@:2}"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $1"; fi
}

repo="$tmp/repo" build="$tmp/build"
mkdir -p "$repo/docs/img" "$build/tools"
printf 'png' > "$repo/docs/img/plot.png"
cat > "$repo/docs/theory.md" <<'MD'
# Theory
## 4.2 The corrected u2, and why the printed one is wrong
## Twice
## Twice
MD
printf '#!/bin/sh\n[ "$1" = --help ] && exit 0\nexit 1\n' > "$build/tools/ddmr-good"
printf '#!/bin/sh\nexit 3\n' > "$build/tools/ddmr-bad"
chmod +x "$build/tools/ddmr-good" "$build/tools/ddmr-bad"
good_readme() {
  cat <<'MD'
# Fixture
![plot](docs/img/plot.png) [theory](docs/theory.md#42-the-corrected-u2-and-why-the-printed-one-is-wrong)
[again](docs/theory.md#twice-1) [web](https://example.org/nothing) `[code](not/a/link.md)`
```sh
build/tools/ddmr-good --scenario x.yaml   # [not a link](nowhere.md)
```
MD
}

good_readme > "$repo/README.md"
out=$("$python" "$checker" "$repo" "$build"); rc=$?
check "a repository whose links all resolve passes (got $rc: $out)" [ "$rc" -eq 0 ]

expect_problem() {  # expect_problem DESCRIPTION EXTRA_README_TEXT PATTERN
  { good_readme; printf '%s\n' "$2"; } > "$repo/README.md"
  out=$("$python" "$checker" "$repo" "$build"); rc=$?
  check "$1: exit 1 (got $rc)" [ "$rc" -eq 1 ]
  check "$1: reported ($out)" grep -q -- "$3" <<< "$out"
}
expect_problem "a link to a missing file" "[x](docs/missing.md)" "no such file docs/missing.md"
expect_problem "a missing anchor" "[x](docs/theory.md#no-such-section)" "no heading with anchor #no-such-section"
expect_problem "a third duplicate anchor" "[x](docs/theory.md#twice-2)" "no heading with anchor #twice-2"
expect_problem "a missing image" "![x](docs/img/gone.png)" "no such file docs/img/gone.png"
expect_problem "an absolute path" "[x](/etc/passwd)" "absolute path /etc/passwd"
expect_problem "a link out of the repository" "[x](../outside.md)" "leaves the repository"
expect_problem "a pointer to ../shared" "see ../shared/design/spec.md" "points outside the repository"
expect_problem "an executable whose --help fails" $'```\nbuild/tools/ddmr-bad --help\n```' "ddmr-bad --help exits 3"
expect_problem "an executable the build lacks" $'```\nddmr-missing --scenario s.yaml\n```' "ddmr-missing, which the build does not have"
expect_problem "a script that does not exist" $'```\ndeploy/nothing.sh\n```' "deploy/nothing.sh, which does not exist"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
