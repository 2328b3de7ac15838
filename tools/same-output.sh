#!/usr/bin/env bash
# same-output.sh: do two revisions of the `saddlepath` command print the same bytes?
#
# Usage: tools/same-output.sh REV_A REV_B        (any git revisions: main, a branch, a commit)
#
# Builds saddlepath-cli in release at each revision (in temporary git worktrees, each with its
# own CARGO_TARGET_DIR in the temporary directory; set SAME_OUTPUT_TARGET to a directory to
# build both there instead and reuse its dependencies), then runs the same commands with both
# binaries and compares what each prints (stdout, stderr and exit status) byte for byte:
#
#   for every preset (convex concave circle heart), K in 10 100 1000, and for the DMP, the SMP
#   with the paper's timing and the SMP with designed timing (--dwell auto):
#     learn --format json              (its output is the weights file the next command reads)
#     eval --weights FILE --format json
#     rollout --learn --activations --format csv
#   and for every K: timing --kernels K, timing --kernels K --dwell auto.
#
# A revision whose `rollout --help` lists --grid has flags whose defaults may differ from the
# older ones; with such a binary the old behaviour is pinned explicitly: --dwell paper and
# --grid script on the SMP's runs with the paper's timing, --grid steps on those with --dwell
# auto, --grid script on the DMP's, each only on the subcommands whose --help lists the flag.
#
# Prints one line per command (`same` or `DIFFERENT`, with the output's sha256 and size; for a
# difference both hashes and sizes and the first line that differs; where both binaries refuse
# a command alike, their exit status and error), then `N passed, M failed`.
# SAME_OUTPUT_HASHES=FILE keeps the table of every output's sha256 and size (tab-separated).
# Outputs are hashed and deleted as it goes (a K = 1000 rollout with activations is tens of MB).
# Exits 0 when every output is the same, 1 when some differ, 2 on a usage or build error.
set -euo pipefail

usage() {
    sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
}
[[ $# -eq 2 ]] || usage

repo=$(git rev-parse --show-toplevel)
rev_a=$(git -C "$repo" rev-parse --verify --quiet "$1^{commit}") || {
    echo "error: $1 is not a revision" >&2
    exit 2
}
rev_b=$(git -C "$repo" rev-parse --verify --quiet "$2^{commit}") || {
    echo "error: $2 is not a revision" >&2
    exit 2
}

work=$(mktemp -d "${TMPDIR:-/tmp}/same-output.XXXXXX")
cleanup() {
    local wt
    for wt in "$work"/src-a "$work"/src-b; do
        if [[ -d $wt ]]; then
            git -C "$repo" worktree remove --force "$wt" || true
        fi
    done
    rm -rf "$work"
    git -C "$repo" worktree prune || true
}
trap cleanup EXIT

started=$SECONDS

# build LABEL REV: the release binary of REV at $work/bin-LABEL.
build() {
    local label=$1 rev=$2
    local src="$work/src-$label"
    local target=$work/target-$label
    if [[ -n ${SAME_OUTPUT_TARGET:-} ]]; then
        target=$(realpath -m "$SAME_OUTPUT_TARGET")
    fi
    git -C "$repo" worktree add --detach --quiet "$src" "$rev"
    echo "building $label = $(git -C "$repo" log -1 --format='%h %s' "$rev" | cut -c1-70)" >&2
    (cd "$src" && CARGO_TARGET_DIR=$target cargo build --quiet --release -p saddlepath-cli) || {
        echo "error: the build of $rev failed" >&2
        exit 2
    }
    cp "$target/release/saddlepath" "$work/bin-$label"
    mkdir -p "$work/run-$label"
}
build a "$rev_a"
build b "$rev_b"
built=$SECONDS

# What each binary's subcommands accept, read once from their --help.
declare -A help
for label in a b; do
    for sub in learn eval rollout timing; do
        help[$label.$sub]=$("$work/bin-$label" "$sub" --help)
    done
done

# accepts LABEL SUBCOMMAND FLAG: whether that binary's subcommand lists the flag.
accepts() {
    grep -qE -- "(^|[[:space:],])$3([[:space:]=,]|$)" <<<"${help[$1.$2]}"
}

# pinned LABEL SUBCOMMAND TIMING: the flags that pin the old behaviour (TIMING: dmp, paper, auto).
pinned() {
    local label=$1 sub=$2 timing=$3
    accepts "$label" rollout --grid || return 0
    case $timing in
    paper)
        if accepts "$label" "$sub" --dwell; then printf '%s\n' --dwell paper; fi
        if accepts "$label" "$sub" --grid; then printf '%s\n' --grid script; fi
        ;;
    auto)
        if accepts "$label" "$sub" --grid; then printf '%s\n' --grid steps; fi
        ;;
    dmp)
        if accepts "$label" "$sub" --grid; then printf '%s\n' --grid script; fi
        ;;
    esac
}

# run LABEL OUT KEEP TIMING ARGS...: runs the binary in its own directory (so relative file
# names read the same in both runs) and writes stdout, stderr and the exit status to OUT; with
# KEEP a file name, stdout is also left in that directory under it.
run() {
    local label=$1 out=$2 keep=$3 timing=$4
    shift 4
    local extra=()
    mapfile -t extra < <(pinned "$label" "$1" "$timing")
    local status=0
    (cd "$work/run-$label" && "$work/bin-$label" "$@" "${extra[@]}" >"$out.stdout" 2>"$out.stderr") ||
        status=$?
    {
        cat "$out.stdout"
        printf -- '--- stderr\n'
        cat "$out.stderr"
        printf -- '--- exit status %d\n' "$status"
    } >"$out"
    if [[ -n $keep ]]; then
        mv "$out.stdout" "$work/run-$label/$keep"
    fi
    rm -f "$out.stdout" "$out.stderr"
}

passed=0
failed=0
hashes=${SAME_OUTPUT_HASHES:-$work/hashes.tsv}
printf 'sha256_a\tbytes_a\tsha256_b\tbytes_b\tcommand\n' >"$hashes"

# compare KEEP TIMING ARGS...: runs the command with both binaries (TIMING: dmp, paper or auto,
# for the pinning flags; KEEP: as for run) and reports.
compare() {
    local keep=$1 timing=$2
    shift 2
    local out_a="$work/out-a" out_b="$work/out-b"
    run a "$out_a" "$keep" "$timing" "$@"
    run b "$out_b" "$keep" "$timing" "$@"
    local hash_a hash_b size_a size_b
    hash_a=$(sha256sum "$out_a" | cut -d' ' -f1)
    hash_b=$(sha256sum "$out_b" | cut -d' ' -f1)
    size_a=$(wc -c <"$out_a")
    size_b=$(wc -c <"$out_b")
    printf '%s\t%s\t%s\t%s\t%s\n' "$hash_a" "$size_a" "$hash_b" "$size_b" "$*" >>"$hashes"
    if [[ $hash_a == "$hash_b" && $size_a == "$size_b" ]]; then
        passed=$((passed + 1))
        # Both refusing the same way is the same output too, but worth seeing.
        local status note=""
        status=$(tail -n 1 "$out_a")
        status=${status#--- exit status }
        if [[ $status != 0 ]]; then
            note="  (both exit $status: $(sed -n '/^--- stderr$/{n;p;q}' "$out_a" | cut -c1-100))"
        fi
        printf 'same       %.16s %10d B  %s%s\n' "$hash_a" "$size_a" "$*" "$note"
    else
        failed=$((failed + 1))
        printf 'DIFFERENT  %s\n' "$*"
        printf '    a: sha256 %s, %d bytes%s\n' "$hash_a" "$size_a" "$(pinned_note a "$1" "$timing")"
        printf '    b: sha256 %s, %d bytes%s\n' "$hash_b" "$size_b" "$(pinned_note b "$1" "$timing")"
        # Both captures end with their exit status line, so neither is a prefix of the other.
        local line
        line=$(cmp "$out_a" "$out_b" 2>&1 | sed -n 's/.*line \([0-9][0-9]*\).*/\1/p' || true)
        line=${line:-1}
        printf '    first difference, line %d:\n' "$line"
        printf '    a: %.300s\n' "$(sed -n "${line}p" "$out_a")"
        printf '    b: %.300s\n' "$(sed -n "${line}p" "$out_b")"
    fi
    rm -f "$out_a" "$out_b"
}

# pinned_note LABEL SUBCOMMAND TIMING: the pinning flags a binary got, for a difference's report.
pinned_note() {
    local flags
    flags=$(pinned "$1" "$2" "$3" | tr '\n' ' ')
    if [[ -n $flags ]]; then printf ' (with %s)' "${flags% }"; fi
}

for preset in convex concave circle heart; do
    for k in 10 100 1000; do
        for timing in dmp paper auto; do
            model=smp
            dwell=()
            case $timing in
            dmp) model=dmp ;;
            auto) dwell=(--dwell auto) ;;
            esac
            task=(--model "$model" --trajectory "$preset" --kernels "$k" "${dwell[@]}")
            weights="weights-$timing-$preset-$k.json"
            compare "$weights" "$timing" learn "${task[@]}" --format json
            compare "" "$timing" eval "${task[@]}" --weights "$weights" --format json
            compare "" "$timing" rollout "${task[@]}" --learn --activations --format csv
        done
    done
done
for k in 10 100 1000; do
    compare "" paper timing --kernels "$k"
    compare "" auto timing --kernels "$k" --dwell auto
done

echo "builds $((built - started)) s, commands $((SECONDS - built)) s" >&2
echo "$passed passed, $failed failed"
[[ $failed -eq 0 ]]
