# Fixture of ParaView.OpenOutputs: a banana and an apple in random poses, their
# comparison directory, and one signed distance field, all written by shapesim.
#   cmake -Dshapesim=<exe> -Dout=<dir> -P MakeOutputs.cmake
foreach (var shapesim out)
  if (NOT DEFINED ${var})
    message(FATAL_ERROR "MakeOutputs.cmake: -D${var}=... is required")
  endif ()
endforeach ()

# A clean directory each run, so no file from an earlier run can pass for a new one.
file(REMOVE_RECURSE "${out}")
file(MAKE_DIRECTORY "${out}")

function(run)
  string(JOIN " " line ${ARGN})
  message(STATUS "shapesim ${line}")
  execute_process(COMMAND "${shapesim}" ${ARGN} RESULT_VARIABLE rc)
  if (NOT rc EQUAL 0)
    message(FATAL_ERROR "shapesim ${line} failed (exit ${rc})")
  endif ()
endfunction()

run(generate banana --random-pose 7 -o "${out}/banana.vtp")
run(generate apple --random-pose 11 -o "${out}/apple.vtp")
run(compare "${out}/banana.vtp" "${out}/apple.vtp" --out "${out}/compare" --resolution 64)
run(sdf "${out}/apple.vtp" -o "${out}/apple_sdf.vti" --resolution 32)
