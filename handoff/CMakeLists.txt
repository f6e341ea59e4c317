# handoff: what symdock hands to others. The plan directory, the sample table, limits, CRC-32 and
# SHA-256, the export formats' writers and readers, verification, and atomic output files.
symdock_add_library(NAME handoff DEPS symdock::planner fmt::fmt)
