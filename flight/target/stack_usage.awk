# symdock flight target — worst-case stack of a root function from GCC's call graphs
# (-fstack-usage -fcallgraph-info=su: one .ci file per source), docs/flight.md §8.
#   awk -v root=sdf_step -f stack_usage.awk *.ci
# Prints the deepest chain root -> ... with each frame and the total. Functions without stack
# information (libm, memset: not compiled with -fstack-usage) count 0 and are listed as "+lib";
# the painted-stack measurement of replay.c includes them. There is no recursion (a cycle would be
# reported as an error).
function cost(f,    i, n, best, c, t) {
  if (f in memo) return memo[f];
  if (f in active) { print "stack_usage: recursion through " f > "/dev/stderr"; exit 2 }
  active[f] = 1
  best = 0; next_of[f] = ""
  n = nedges[f]
  for (i = 1; i <= n; ++i) {
    t = edge[f, i]
    c = cost(t)
    if (c > best || next_of[f] == "") { best = c; next_of[f] = t }
  }
  delete active[f]
  memo[f] = frame[f] + best
  return memo[f]
}
/^node:/ {
  match($0, /title: "[^"]*"/); title = substr($0, RSTART + 8, RLENGTH - 9)
  name[title] = title; sub(/.*:/, "", name[title])
  if (match($0, /\\n[0-9]+ bytes/)) { s = substr($0, RSTART + 2, RLENGTH - 2); sub(/ bytes/, "", s); frame[title] = s + 0; known[title] = 1 }
  else if (!(title in known)) { frame[title] = 0 }
}
/^edge:/ {
  match($0, /sourcename: "[^"]*"/); s = substr($0, RSTART + 13, RLENGTH - 14)
  match($0, /targetname: "[^"]*"/); t = substr($0, RSTART + 13, RLENGTH - 14)
  if (!((s, t) in seen)) { seen[s, t] = 1; edge[s, ++nedges[s]] = t }
}
END {
  total = cost(root)
  chain = ""; f = root
  while (f != "") { chain = chain (chain == "" ? "" : " -> ") name[f] (f in known ? " " frame[f] : " +lib"); f = next_of[f] }
  printf "stack %s: %d bytes (%s)\n", root, total, chain
}
