# throwmap_warnings(target): strict warnings for our own code only; third-party headers come in as SYSTEM.
function(throwmap_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                           -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  # GCC 12 reports -Wrestrict false positives inside std::string's inlined memcpy (GCC bug 105329).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(THROWMAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
