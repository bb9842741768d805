# Shared by the sweep ctest scripts.
# Rows of a sweep.csv without the timing columns (fps_tracking, fps_servoing, fps_total, wall_seconds).
function(untimed csv var)
  file(STRINGS ${csv} lines)
  set(acc "")
  foreach(l IN LISTS lines)
    string(REGEX REPLACE "(,[^,]*),[^,]*,[^,]*,[^,]*,[^,]*$" "\\1" l "${l}")
    string(APPEND acc "${l}\n")
  endforeach()
  set(${var} "${acc}" PARENT_SCOPE)
endfunction()
