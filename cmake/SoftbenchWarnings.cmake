# softbench_target_defaults(<target>): warnings for project code only (third-party
# headers come in as SYSTEM includes through the imported targets).
function(softbench_target_defaults tgt)
  target_compile_options(${tgt} PRIVATE -Wall -Wextra)
endfunction()
