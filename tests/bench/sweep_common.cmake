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

# csv_without(<csv file> <out var> <column regex>): the file's text with every column whose
# header name matches the regex removed (quoted cells with commas handled), e.g. the timing
# columns "^(fps_.*|wall_seconds|ms_.*)$". ; [ ] come back as <semicolon> <lbracket> <rbracket>.
function(csv_without csv var regex)
  file(READ ${csv} text)
  # ; [ ] would split or join CMake list items: compare them as placeholders.
  string(REPLACE ";" "<semicolon>" text "${text}")
  string(REPLACE "[" "<lbracket>" text "${text}")
  string(REPLACE "]" "<rbracket>" text "${text}")
  string(REPLACE "\n" ";" lines "${text}")
  set(keep "")
  set(acc "")
  set(first TRUE)
  foreach(l IN LISTS lines)
    set(rest "${l}")
    set(row "")
    set(i 0)
    set(more ON)
    while(more)
      if(rest MATCHES "^\"")
        string(REGEX MATCH "^\"([^\"]|\"\")*\"" f "${rest}")
      elseif(rest STREQUAL "" OR rest MATCHES "^,")
        set(f "")  # an empty cell (REGEX MATCH refuses empty matches)
      else()
        string(REGEX MATCH "^[^,]+" f "${rest}")
      endif()
      if(first)
        if(f MATCHES "${regex}")
          list(APPEND keep 0)
        else()
          list(APPEND keep 1)
        endif()
      endif()
      list(LENGTH keep nk)
      set(k 1)
      if(i LESS nk)
        list(GET keep ${i} k)
      endif()
      if(k)
        string(APPEND row "${f},")
      endif()
      string(LENGTH "${f}" n)
      string(SUBSTRING "${rest}" ${n} -1 rest)
      if(rest MATCHES "^,")
        string(SUBSTRING "${rest}" 1 -1 rest)
        math(EXPR i "${i} + 1")
      else()
        set(more OFF)
      endif()
    endwhile()
    set(first FALSE)
    string(APPEND acc "${row}\n")
  endforeach()
  set(${var} "${acc}" PARENT_SCOPE)
endfunction()

# json_without(<json file> <out var> <key>...): the file's JSON text with the top-level keys
# removed (timing fields such as fps, wall_seconds), re-serialised by CMake.
function(json_without file var)
  file(READ ${file} s)
  foreach(k IN LISTS ARGN)
    string(JSON s ERROR_VARIABLE err REMOVE "${s}" ${k})
  endforeach()
  set(${var} "${s}" PARENT_SCOPE)
endfunction()

# Finished cells under dir (dir/*/summary.json outside temp folders; each must parse and name a
# status) and leftover temp folders (dir/*.tmp-*).
function(count_cells dir finished temps)
  file(GLOB done LIST_DIRECTORIES false ${dir}/*/summary.json)
  set(n 0)
  foreach(f IN LISTS done)
    if(NOT f MATCHES "\\.tmp-")
      file(READ ${f} s)
      string(JSON status ERROR_VARIABLE err GET "${s}" status)
      if(err)
        message(FATAL_ERROR "${f} is not a complete summary: ${err}")
      endif()
      math(EXPR n "${n} + 1")
    endif()
  endforeach()
  file(GLOB tmp LIST_DIRECTORIES true ${dir}/*.tmp-*)
  list(LENGTH tmp t)
  set(${finished} ${n} PARENT_SCOPE)
  set(${temps} ${t} PARENT_SCOPE)
endfunction()

# Runs the shell command `cmd` (a softbench suite or sweep writing its cells under `dir`) in the
# background, waits until a cell folder holds summary.json, then sends SIG to it. rc_var: its
# exit code, or "timeout" (killed after 120 s without a finished cell).
function(interrupt_after_first_cell cmd sig dir rc_var)
  execute_process(COMMAND sh -c "${cmd} 2>\"${dir}.log\" &
pid=$!
i=0
while [ $i -lt 1200 ]; do
  for f in \"${dir}\"/*/summary.json; do
    case \"$f\" in *.tmp-*|*'*'*) ;; *) kill -${sig} $pid; wait $pid; echo $?; exit 0;; esac
  done
  i=$((i+1)); sleep 0.1
done
kill -9 $pid; echo timeout"
                  OUTPUT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(${rc_var} "${rc}" PARENT_SCOPE)
endfunction()
