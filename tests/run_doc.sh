#!/usr/bin/env bash
# Runs a document as a reader would: in an empty folder, with the tools on the
# PATH, it writes every block marked <!-- file: NAME --> to NAME, runs every
# ```sh block in order (one shell each, stopping at the first failure) and
# checks every block marked <!-- output --> against what the shell block
# before it printed (timings such as "1.2 s" aside).
#   run_doc.sh DOC WORK TOOLS_DIR
set -euo pipefail
doc=$1 work=$2 tools=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export PATH="$tools:$PATH"

without_timings() { sed -E 's/[0-9]+\.[0-9]+ s([,;) ]|$)/<time> s\1/g'; }

mode="" pending="" block="" last="" commands=0 outputs=0 files=0 line_no=0
while IFS= read -r line || [ -n "$line" ]; do
  line_no=$((line_no + 1))
  if [ -z "$mode" ]; then
    if [[ $line =~ ^\<!--\ file:\ ([A-Za-z0-9_./-]+)\ --\>$ ]]; then pending="file:${BASH_REMATCH[1]}"; continue; fi
    if [[ $line == "<!-- output -->" ]]; then pending="output"; continue; fi
    if [[ $line =~ ^\`\`\`([a-z]*)$ ]]; then
      mode=${pending:-${BASH_REMATCH[1]}}
      [ -n "$mode" ] || mode="text"
      pending="" block="" start=$line_no
    fi
    continue
  fi
  if [[ $line == '```' ]]; then
    case $mode in
      file:*)
        mkdir -p "$(dirname "${mode#file:}")"
        printf '%s' "$block" > "${mode#file:}"
        files=$((files + 1)) ;;
      sh)
        commands=$((commands + 1))
        echo "--- $doc:$start"
        printf '%s' "$block"
        if ! last=$(bash -euo pipefail -c "$block"); then
          printf '%s\n' "$last"
          echo "FAILED: the commands at $doc:$start" >&2
          exit 1
        fi
        printf '%s\n' "$last" ;;
      output)
        outputs=$((outputs + 1))
        if ! diff <(printf '%s' "$block" | without_timings) <(printf '%s\n' "$last" | without_timings) > diff.txt; then
          cat diff.txt
          echo "FAILED: the output shown at $doc:$start is not what the commands above it print (< shown, > printed)" >&2
          exit 1
        fi ;;
    esac
    mode=""
    continue
  fi
  block+="$line"$'\n'
done < "$doc"
[ -z "$mode" ] || { echo "FAILED: unclosed block at $doc:$start" >&2; exit 1; }
echo "$doc: $files files written, $commands command blocks run, $outputs outputs as shown"
[ "$commands" -gt 0 ]
