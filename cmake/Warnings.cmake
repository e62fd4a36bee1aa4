# throwmap_warnings(target): strict warnings for our own code only; third-party headers come in as SYSTEM.
function(throwmap_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                           -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  if(THROWMAP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
