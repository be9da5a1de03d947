# paper-checks/: the paper's printed numbers as data (paper_numbers.tsv, table1.tsv, literature.tsv;
# compiled into the theory library) and one ctest per printed number, labelled `paper` and `unit`
# (`theory_input` and `unit` for the rows that are the theory's input, the named theta_e).
add_executable(paper_check paper_check.cpp)
target_link_libraries(paper_check PRIVATE jamscale::theory)
set_target_properties(paper_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")

file(STRINGS paper_numbers.tsv _lines REGEX "^[a-z][^\t]*\t")
foreach(_line IN LISTS _lines)
  string(REGEX MATCH "^[^\t]+" _id "${_line}")
  if(_id STREQUAL "id")
    continue()  # header row
  endif()
  add_test(NAME paper.${_id} COMMAND paper_check ${_id})
  # A row whose key is a named theta_e is an input of the theory, not a number it predicts:
  # paper_check checks the input (paper_check.cpp), and `ctest -L paper` counts predictions only.
  if(_line MATCHES "^[^\t]+\ttheta_e\\.")
    set_tests_properties(paper.${_id} PROPERTIES LABELS "theory_input;unit")
  else()
    set_tests_properties(paper.${_id} PROPERTIES LABELS "paper;unit")
  endif()
endforeach()
