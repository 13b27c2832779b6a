# Sanitizer builds: -DPOSH_SANITIZE=address,undefined (or thread, or any list -fsanitize= takes).
# Every target of this project (libraries, tool, tests, demos, perf) is compiled and linked with
# the sanitizers; the consumer test (tests/consumer) receives the same flags through
# POSH_SANITIZE_FLAGS so that an installed sanitized library is never linked into an unsanitized
# program. UBSan findings abort (-fno-sanitize-recover), so a finding fails its test instead of
# only printing. Use a separate build directory per sanitizer (build-asan, build-tsan); see
# scripts/sanitize.sh.
set(POSH_SANITIZE "" CACHE STRING
  "Comma-separated sanitizers for -fsanitize= (e.g. address,undefined or thread); empty: none")

set(POSH_SANITIZE_FLAGS "")
if(POSH_SANITIZE)
  if(POSH_SANITIZE MATCHES "thread" AND POSH_SANITIZE MATCHES "address")
    message(FATAL_ERROR "POSH_SANITIZE: thread and address cannot be combined")
  endif()
  set(POSH_SANITIZE_FLAGS -fsanitize=${POSH_SANITIZE} -fno-omit-frame-pointer -g)
  if(POSH_SANITIZE MATCHES "undefined")
    list(APPEND POSH_SANITIZE_FLAGS -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${POSH_SANITIZE_FLAGS})
  add_link_options(-fsanitize=${POSH_SANITIZE})
  message(STATUS "POSH_SANITIZE: ${POSH_SANITIZE_FLAGS}")
endif()
