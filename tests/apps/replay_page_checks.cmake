# What the replay browser tests share (included by replay_browser.cmake and
# replay_browser_crowded.cmake), with cli_checks.cmake's run().
include(${CMAKE_CURRENT_LIST_DIR}/cli_checks.cmake)
#
# replay_data(PAGE JSON_OUT): the JSON of PAGE's (replay.html's text)
# replay-data script; fails when the page has none.
function(replay_data page json_out)
  match_groups("${page}" "<script type=\"application/json\" id=\"replay-data\">([^<]*)</script>"
               "replay.html holds no replay-data script" json)
  set(${json_out} "${json}" PARENT_SCOPE)
endfunction()

#
# check_placed_labels(FRAME LABELS IDS_OUT COUNT_OUT): LABELS is the page's
# "#labels" text, one "id x y w h" rectangle per placed label separated by
# ';' or '|'. Fails unless every rectangle is well formed, inside the 900 x
# 640 canvas and disjoint from every other; IDS_OUT receives the anchors
# whose label is placed, in order, and COUNT_OUT their number.
function(check_placed_labels frame labels ids_out count_out)
  string(REPLACE ";" "|" rects "${labels}")
  string(REPLACE "|" ";" rects "${rects}")
  list(LENGTH rects placed)
  set(label_ids "")
  set(i 0)
  foreach(r IN LISTS rects)
    if(NOT r MATCHES "^(-?[0-9]+) (-?[0-9]+) (-?[0-9]+) ([0-9]+) ([0-9]+)$")
      message(FATAL_ERROR "frame ${frame}: bad label rectangle '${r}'")
    endif()
    list(APPEND label_ids ${CMAKE_MATCH_1})
    set(x${i} ${CMAKE_MATCH_2})
    set(y${i} ${CMAKE_MATCH_3})
    math(EXPR r${i} "${CMAKE_MATCH_2} + ${CMAKE_MATCH_4}")
    math(EXPR b${i} "${CMAKE_MATCH_3} + ${CMAKE_MATCH_5}")
    if(x${i} LESS 0 OR y${i} LESS 0 OR r${i} GREATER 900 OR b${i} GREATER 640)
      message(FATAL_ERROR "frame ${frame}: label '${r}' leaves the canvas")
    endif()
    math(EXPR i "${i} + 1")
  endforeach()
  set(overlapping "")
  if(placed GREATER 1)
    math(EXPR last "${placed} - 1")
    foreach(i RANGE ${last})
      math(EXPR first "${i} + 1")
      if(first GREATER last)
        break()
      endif()
      foreach(j RANGE ${first} ${last})
        if(x${i} LESS r${j} AND x${j} LESS r${i} AND y${i} LESS b${j} AND y${j} LESS b${i})
          list(GET rects ${i} ri)
          list(GET rects ${j} rj)
          list(APPEND overlapping "[${ri}] and [${rj}]")
        endif()
      endforeach()
    endforeach()
  endif()
  if(overlapping)
    list(LENGTH overlapping n)
    message(FATAL_ERROR "frame ${frame}: ${n} pairs of labels overlap (id x y w h): ${overlapping}")
  endif()
  set(${ids_out} "${label_ids}" PARENT_SCOPE)
  set(${count_out} ${placed} PARENT_SCOPE)
endfunction()

# open_replay_page(FILE FRAGMENT OUT): OUT is the DOM of FILE (a page under
# DIR) opened at #FRAGMENT in headless CHROMIUM once its scripts ran, also
# written to DIR/domN.html; fails on a JavaScript error or a browser that
# fails after a first page opened. When chromium cannot open the first page,
# prints SKIP and sets OUT to "" (the caller returns). Each start gets a
# fresh profile, removed after: a browser that still holds the previous one
# while it exits would make the next start fail (profile in use).
string(RANDOM LENGTH 8 replay_profile_tag)
set(replay_chromium_flags --headless --no-sandbox --disable-gpu --disable-background-networking
                          --disable-component-update --disable-sync --no-first-run --virtual-time-budget=3000)
set(replay_dump_count 0)
function(open_replay_page file fragment out)
  math(EXPR n "${replay_dump_count} + 1")
  set(replay_dump_count ${n} PARENT_SCOPE)
  execute_process(COMMAND ${CHROMIUM} ${replay_chromium_flags} --user-data-dir=${DIR}/profile-${replay_profile_tag}-${n}
                          --dump-dom "file://${file}#${fragment}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE dom ERROR_VARIABLE err TIMEOUT 120)
  file(REMOVE_RECURSE ${DIR}/profile-${replay_profile_tag}-${n})
  if(NOT rc EQUAL 0 OR dom STREQUAL "")
    if(n EQUAL 1)
      message("SKIP: chromium could not be started (${rc}): ${err}")
      set(${out} "" PARENT_SCOPE)
      return()
    endif()
    message(FATAL_ERROR "chromium failed on #${fragment} (${rc}): ${err}")
  endif()
  file(WRITE ${DIR}/dom${n}.html "${dom}")
  if(NOT dom MATCHES "<pre id=\"errors\"></pre>")
    string(REGEX MATCH "<pre id=\"errors\">[^<]*</pre>" errors "${dom}")
    message(FATAL_ERROR "#${fragment}: the replay page reported JavaScript errors: ${errors}")
  endif()
  set(${out} "${dom}" PARENT_SCOPE)
endfunction()

# page_element(DOM ID OUT): OUT is the text of DOM's <div> or <span> with id
# ID; fails when there is none.
function(page_element dom id out)
  match_groups("${dom}" "<(div|span) id=\"${id}\"[^>]*>([^<]*)</(div|span)>" "the replay page has no element #${id}" -
               text)
  set(${out} "${text}" PARENT_SCOPE)
endfunction()
