#!/usr/bin/env bash
# The layers of the tree, checked on every include of the sources (tests/CMakeLists.txt runs
# this as the ctest `layering`):
#   common/           libraries shared by the roles: include only common/ and idl/
#   replay/ actor/ learner/   the roles: common/, idl/ and their own folder
#   tools/            the commands around the roles: anything but tests/
#   tests/ fuzz/      anything
# A test source (*_test.cc, test_support.h) may also include tests/ (the harness) and, in a
# role's folder, the other roles (a test drives one role's core against another's). A lower
# layer that needs a higher one must get it through an interface it owns, not an include.
set -euo pipefail
src=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$src"
allowed() {  # folder of the including file -> allowed top-level folders
  case "$1" in
    common) echo "common idl" ;;
    replay) echo "common idl replay" ;;
    actor) echo "common idl actor" ;;
    learner) echo "common idl learner" ;;
    tools) echo "common idl replay actor learner tools" ;;
    *) echo "*" ;;
  esac
}
bad=0
checked=0
files=$(git ls-files '*.cc' '*.h' 2>/dev/null || find . -name '*.cc' -o -name '*.h' | sed 's#^\./##')
while IFS=: read -r file line inc; do
  [[ $inc == */* ]] || continue  # a generated header (idlc's camrl.h) or one beside the file
  top=${file%%/*}
  ok=$(allowed "$top")
  [[ $ok == "*" ]] && continue
  case "$file" in
    *_test.cc | *test_support.h | *test_env_data.h)
      ok="$ok tests"
      [[ $top == replay || $top == actor || $top == learner ]] && ok="$ok replay actor learner"
      ;;
  esac
  dir=${inc%%/*}
  checked=$((checked + 1))
  if [[ " $ok " != *" $dir "* ]]; then
    echo "layering: $file:$line includes \"$inc\": $top/ may include only: $ok" >&2
    bad=$((bad + 1))
  fi
done < <(grep -Hno '^#include "[^"]*"' $files | sed -E 's/^([^:]*):([0-9]+):#include "(.*)"/\1:\2:\3/')

# The same for link dependencies: a CMakeLists.txt names no library a higher layer defines.
targets_of() { grep -ho 'add_library([a-z0-9_]*' $(find "$@" -name CMakeLists.txt) | sed 's/add_library(//'; }
check_links() {  # folder, then the folders above it
  local low=$1
  shift
  for t in $(targets_of "$@"); do
    while IFS= read -r hit; do
      echo "layering: $hit links $t, a library of a higher layer" >&2
      bad=$((bad + 1))
    done < <(grep -nw "$t" $(find "$low" -name CMakeLists.txt) | grep -v 'add_library(' || true)
  done
}
check_links common replay actor learner tools
for role in replay actor learner; do check_links "$role" tools; done
echo "layering: $checked includes checked, $bad across a layer"
((bad == 0))
