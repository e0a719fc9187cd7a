# Writes the version .cpp (cmake -P, run at every build by the imp_version_id target).
# In: IN (template), OUT (generated .cpp), VERSION, SOURCE_DIR, GIT (may be empty or NOTFOUND).
# configure_file leaves OUT untouched when its text is unchanged: an unchanged id costs no
# recompilation, a new commit recompiles this one file.
set(IMP_VERSION "${VERSION}")
set(IMP_BUILD_ID "unknown")
if(GIT AND EXISTS "${GIT}")
  # --no-optional-locks: never take the index lock, so a build does not race a commit made in
  # the same checkout at the same moment.
  execute_process(
    COMMAND "${GIT}" --no-optional-locks -C "${SOURCE_DIR}" describe --always --dirty --tags
    OUTPUT_VARIABLE describe
    RESULT_VARIABLE rc
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  # A source tree that is not a checkout makes git fail (or describe another repository above
  # it: the check that SOURCE_DIR is the top level rules that out).
  execute_process(
    COMMAND "${GIT}" --no-optional-locks -C "${SOURCE_DIR}" rev-parse --show-toplevel
    OUTPUT_VARIABLE top
    RESULT_VARIABLE top_rc
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET)
  get_filename_component(source_real "${SOURCE_DIR}" REALPATH)
  if(top_rc EQUAL 0)
    get_filename_component(top "${top}" REALPATH)
  endif()
  if(rc EQUAL 0 AND NOT describe STREQUAL "" AND top_rc EQUAL 0 AND top STREQUAL source_real)
    set(IMP_BUILD_ID "${describe}")
  endif()
endif()
# Only characters a C string literal takes as they are.
string(REGEX REPLACE "[^A-Za-z0-9._+-]" "_" IMP_BUILD_ID "${IMP_BUILD_ID}")
configure_file("${IN}" "${OUT}" @ONLY)
