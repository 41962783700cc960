# Writes the Berkeley and SysV size reports of an ELF, plus flash/RAM totals, to OUT.
execute_process(COMMAND ${SIZE} -B ${ELF} OUTPUT_VARIABLE berkeley RESULT_VARIABLE rc1)
execute_process(COMMAND ${SIZE} -A -x ${ELF} OUTPUT_VARIABLE sysv RESULT_VARIABLE rc2)
if(rc1 OR rc2)
  message(FATAL_ERROR "size failed for ${ELF}")
endif()
# Berkeley line: text data bss dec hex filename
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" _m "${berkeley}")
set(text ${CMAKE_MATCH_1})
set(data ${CMAKE_MATCH_2})
set(bss ${CMAKE_MATCH_3})
math(EXPR flash "${text} + ${data}")
math(EXPR ram "${data} + ${bss}")
file(WRITE ${OUT} "flash_bytes ${flash}\nram_bytes ${ram}\n(text ${text} data ${data} bss ${bss}; ram includes the stack reservation)\n\n${berkeley}\n${sysv}")
