# Runs `anchoring run --replay` on the bundled demo input and opens replay.html
# in headless Chromium at #frame=FRAME with every control present. Checks that
# the page loads without JavaScript errors; draws exactly the anchors that
# exist at that frame according to the event log (Discover/Find up to the
# frame, minus Destroy); places labels inside the canvas that never overlap,
# each drawn anchor having a placed label or being listed as hidden; lists
# the frame's events; that a selected anchor's details are shown and its
# label placed first; that the toggles change what is drawn (edges=0: no
# edge, labels=0: no label, outofview=0: only the anchors in view); that
# keys step the frames (right, left, Home, End); that the replay data carries
# the recording's truth and, with --replay-stride 7, every event of the log;
# and that a screenshot is a non-empty PNG.
# Inputs: -DANCHORING=<program> -DDEMO=<data/demo> -DDIR=<work dir> -DFRAME=<n>
# -DVIEW_FRAME=<n, a frame with anchors in and out of view> [-DCHROMIUM=<browser>]
include(${CMAKE_CURRENT_LIST_DIR}/replay_page_checks.cmake)
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
run(${ANCHORING} 0 run ${DEMO}/recording --model ${DEMO}/model.json --out ${DIR}/out --replay --progress-every 0)
foreach(f replay.html last_frame.png events.jsonl)
  if(NOT EXISTS ${DIR}/out/${f})
    message(FATAL_ERROR "anchoring run --replay did not write ${f}")
  endif()
endforeach()
file(READ ${DIR}/out/last_frame.png png_head LIMIT 8 HEX)
if(NOT png_head STREQUAL "89504e470d0a1a0a")
  message(FATAL_ERROR "last_frame.png is not a PNG (${png_head})")
endif()

# The anchors alive after frame FRAME and the events the page lists with it
# (the frame's own and the fluents' Finds since the frame before), recounted
# from the event log.
file(STRINGS ${DIR}/out/events.jsonl lines)
set(alive "")
set(frame_events 0)
set(pending_finds 0)
set(previous_frame -1)
foreach(line IN LISTS lines)
  string(JSON kind GET "${line}" kind)
  string(JSON anchor GET "${line}" anchor)
  string(JSON frame ERROR_VARIABLE no_frame GET "${line}" frame)
  if(no_frame)
    math(EXPR pending_finds "${pending_finds} + 1")
    if(previous_frame LESS FRAME)
      list(APPEND alive ${anchor})
    endif()
    continue()
  endif()
  if(NOT frame EQUAL previous_frame)
    if(frame EQUAL FRAME)
      math(EXPR frame_events "${frame_events} + ${pending_finds}")
    endif()
    set(pending_finds 0)
    set(previous_frame ${frame})
  endif()
  if(frame EQUAL FRAME)
    math(EXPR frame_events "${frame_events} + 1")
  endif()
  if(frame GREATER FRAME)
    continue()
  endif()
  if(kind STREQUAL "discover")
    list(APPEND alive ${anchor})
  elseif(kind STREQUAL "destroy" OR kind STREQUAL "merge")
    list(REMOVE_ITEM alive ${anchor})
  endif()
endforeach()
list(LENGTH alive expected_count)
if(expected_count EQUAL 0)
  message(FATAL_ERROR "no anchor alive at frame ${FRAME} in the event log; choose a later frame")
endif()

# The page's data: the anchors of frame FRAME with truth; those in view at
# VIEW_FRAME, which must have some in view and some out of view.
file(READ ${DIR}/out/replay.html page)
replay_data("${page}" replay_json)
string(JSON frame_count LENGTH "${replay_json}" frames)
math(EXPR last_index "${frame_count} - 1")
string(JSON last_frame GET "${replay_json}" frames ${last_index} frame)
# Sets `anchors` to the frame's anchor objects (a CMake list of JSON texts).
function(frame_anchors number anchors)
  foreach(i RANGE ${last_index})
    string(JSON n GET "${replay_json}" frames ${i} frame)
    if(n EQUAL number)
      string(JSON count LENGTH "${replay_json}" frames ${i} anchors)
      set(list "")
      if(count GREATER 0)
        math(EXPR last "${count} - 1")
        foreach(j RANGE ${last})
          string(JSON a GET "${replay_json}" frames ${i} anchors ${j})
          list(APPEND list "${a}")
        endforeach()
      endif()
      set(${anchors} "${list}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "the replay data has no frame ${number}")
endfunction()
frame_anchors(${FRAME} anchors)
set(with_truth 0)
foreach(a IN LISTS anchors)
  string(JSON t ERROR_VARIABLE no_truth GET "${a}" truth)
  if(NOT no_truth)
    math(EXPR with_truth "${with_truth} + 1")
  endif()
endforeach()
if(with_truth EQUAL 0)
  message(FATAL_ERROR "frame ${FRAME}: no anchor of the replay data carries the recording's truth")
endif()
frame_anchors(${VIEW_FRAME} anchors)
set(in_view "")
set(view_all "")
foreach(a IN LISTS anchors)
  string(JSON id GET "${a}" id)
  string(JSON v GET "${a}" in_view)
  list(APPEND view_all ${id})
  if(v)
    list(APPEND in_view ${id})
  endif()
endforeach()
list(LENGTH in_view n_in_view)
list(LENGTH view_all n_view_all)
if(n_in_view EQUAL 0 OR n_in_view EQUAL n_view_all)
  message(FATAL_ERROR "frame ${VIEW_FRAME}: ${n_in_view} of ${n_view_all} anchors in view; choose a frame with some "
                      "anchors in view and some out of view for VIEW_FRAME")
endif()

# With --replay-stride 7 every event of the log is listed with some recorded
# frame (the skipped frames' with the next one, the last frame's too).
run(${ANCHORING} 0 run ${DEMO}/recording --model ${DEMO}/model.json --out ${DIR}/stride --replay --replay-stride 7
    --progress-every 0)
file(READ ${DIR}/stride/replay.html stride_page)
replay_data("${stride_page}" stride_json)
string(JSON stride_frames LENGTH "${stride_json}" frames)
math(EXPR last_stride "${stride_frames} - 1")
set(stride_events 0)
foreach(i RANGE ${last_stride})
  string(JSON n LENGTH "${stride_json}" frames ${i} events)
  math(EXPR stride_events "${stride_events} + ${n}")
endforeach()
string(JSON stride_last GET "${stride_json}" frames ${last_stride} frame)
list(LENGTH lines logged_events)
if(NOT stride_events EQUAL logged_events OR NOT stride_last EQUAL last_frame)
  message(FATAL_ERROR "--replay-stride 7: ${stride_events} events in ${stride_frames} frames up to frame ${stride_last}, "
                      "the event log has ${logged_events} up to frame ${last_frame}")
endif()

if(NOT CHROMIUM)
  find_program(CHROMIUM NAMES chromium chromium-browser google-chrome)
endif()
if(NOT CHROMIUM)
  message("SKIP: no chromium found; the replay page was written but not opened in a browser")
  return()
endif()
# The page open_replay_page opens (replay_page_checks.cmake).
set(page_file replay.html)

# Sets `frame` to the frame the page drew and `ids` to the sorted anchor ids.
function(drawn_anchors dom frame ids)
  match_groups("${dom}" "<div id=\"drawn\" data-frame=\"([0-9]*)\">([^<]*)</div>"
               "the replay page did not report what it drew" drawn_frame drawn_ids)
  set(${frame} "${drawn_frame}" PARENT_SCOPE)
  string(REPLACE " " ";" list "${drawn_ids}")
  list(SORT list COMPARE NATURAL)
  set(${ids} "${list}" PARENT_SCOPE)
endfunction()

# 1. Everything on.
open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}" dom)
if(dom STREQUAL "")
  return()
endif()
foreach(control play slider show-edges show-labels show-outofview events legend)
  if(NOT dom MATCHES "id=\"${control}\"")
    message(FATAL_ERROR "the replay page lacks the control #${control}")
  endif()
endforeach()
drawn_anchors("${dom}" drawn_frame drawn_ids)
if(NOT drawn_frame EQUAL FRAME)
  message(FATAL_ERROR "the page drew frame ${drawn_frame}, expected ${FRAME}")
endif()
list(SORT alive COMPARE NATURAL)
if(NOT "${alive}" STREQUAL "${drawn_ids}")
  message(FATAL_ERROR "frame ${FRAME}: the page drew anchors [${drawn_ids}], the event log has [${alive}]")
endif()
page_element("${dom}" drawn-edges edges)
if(NOT edges GREATER 0)
  message(FATAL_ERROR "frame ${FRAME}: no context edge drawn with edges on")
endif()

# The label rectangles: inside the 900 x 640 canvas, pairwise disjoint; every
# drawn anchor has exactly one placed or hidden label.
page_element("${dom}" labels labels)
page_element("${dom}" hidden-labels hidden)
check_placed_labels(${FRAME} "${labels}" label_ids placed)
if(placed EQUAL 0)
  message(FATAL_ERROR "frame ${FRAME}: no label placed")
endif()
string(REPLACE " " ";" hidden_ids "${hidden}")
set(labelled ${label_ids} ${hidden_ids})
list(SORT labelled COMPARE NATURAL)
if(NOT "${labelled}" STREQUAL "${drawn_ids}")
  message(FATAL_ERROR "frame ${FRAME}: placed [${label_ids}] and hidden [${hidden_ids}] labels are not the drawn anchors")
endif()
list(LENGTH hidden_ids hidden_count)

# The event panel lists the frame's events.
string(REGEX MATCHALL "<li data-anchor=\"-?[0-9]+\" data-kind=\"[a-z]+\"" items "${dom}")
list(LENGTH items listed)
if(NOT listed EQUAL frame_events)
  message(FATAL_ERROR "frame ${FRAME}: the event panel lists ${listed} events, the event log has ${frame_events}")
endif()

# A selected anchor: its details shown, its label placed first.
list(GET drawn_ids -1 selected)
open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}&select=${selected}" dom)
if(NOT dom MATCHES "<div id=\"details\">[^<]*\\(anchor #${selected}\\)")
  message(FATAL_ERROR "select=${selected}: the details of the anchor are not shown")
endif()
page_element("${dom}" labels labels_selected)
if(NOT labels_selected MATCHES "^${selected} ")
  message(FATAL_ERROR "select=${selected}: the selected anchor's label is not placed first (${labels_selected})")
endif()

# 2. Toggles.
open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}&edges=0" dom)
page_element("${dom}" drawn-edges edges_off)
drawn_anchors("${dom}" f ids)
if(NOT edges_off EQUAL 0 OR NOT "${ids}" STREQUAL "${drawn_ids}")
  message(FATAL_ERROR "edges=0: ${edges_off} edges and anchors [${ids}] drawn (expected 0 and [${drawn_ids}])")
endif()
open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}&labels=0" dom)
page_element("${dom}" labels labels_off)
page_element("${dom}" hidden-labels hidden_off)
if(NOT labels_off STREQUAL "" OR NOT hidden_off STREQUAL "")
  message(FATAL_ERROR "labels=0: labels still placed (${labels_off}) or listed hidden (${hidden_off})")
endif()
list(SORT in_view COMPARE NATURAL)
list(SORT view_all COMPARE NATURAL)
open_replay_page(${DIR}/out/${page_file} "frame=${VIEW_FRAME}&outofview=0" dom)
drawn_anchors("${dom}" f ids)
if(NOT "${ids}" STREQUAL "${in_view}")
  message(FATAL_ERROR "frame ${VIEW_FRAME}, outofview=0: drawn [${ids}], the anchors in view are [${in_view}]")
endif()
open_replay_page(${DIR}/out/${page_file} "frame=${VIEW_FRAME}" dom)
drawn_anchors("${dom}" f ids)
if(NOT "${ids}" STREQUAL "${view_all}")
  message(FATAL_ERROR "frame ${VIEW_FRAME}: drawn [${ids}], the frame has [${view_all}]")
endif()

# 3. Keys.
math(EXPR next "${FRAME} + 1")
math(EXPR back "${FRAME} - 2")
foreach(case "ArrowRight=${next}" "ArrowLeft,ArrowLeft=${back}" "Home=0" "End=${last_frame}"
             "ArrowRight,Home,ArrowRight=1")
  string(REPLACE "=" ";" case "${case}")
  list(GET case 0 keys)
  list(GET case 1 expected)
  open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}&keys=${keys}" dom)
  drawn_anchors("${dom}" f ids)
  if(NOT f EQUAL expected)
    message(FATAL_ERROR "keys ${keys} from frame ${FRAME}: the page shows frame ${f}, expected ${expected}")
  endif()
endforeach()

# 3b. The pointer, on a copy of the page with a script appended that moves
# and clicks as a user would (the page itself is unchanged): hovering a placed
# label shows that anchor's tip and leaving the canvas hides it; clicking it
# selects the anchor; an anchor whose label found no room still shows its tip
# when the pointer is over its box (a sweep of the canvas finds every hidden
# one); clicking an event selects the event's anchor.
file(READ ${DIR}/out/replay.html page)
string(CONCAT probe
  "<div id=\"pointer-test\"></div><script>\n"
  "window.addEventListener('load', function () { setTimeout(function () {\n"
  "  var out = [], canvas = document.getElementById('view'), tip = document.getElementById('tip');\n"
  "  var details = document.getElementById('details'), r = canvas.getBoundingClientRect();\n"
  "  function at(type, x, y) { canvas.dispatchEvent(new MouseEvent(type, {clientX: r.left + x, clientY: r.top + y, bubbles: true})); }\n"
  "  function tipId() { var m = /anchor #(\\d+)\\)/.exec(tip.textContent); return tip.hidden || !m ? '-' : m[1]; }\n"
  "  var l = document.getElementById('labels').textContent.split(';')[0].split(' ');\n"
  "  at('mousemove', +l[1] + l[3] / 2, +l[2] + l[4] / 2);\n"
  "  out.push('hover ' + l[0] + ' ' + tipId());\n"
  "  at('click', +l[1] + l[3] / 2, +l[2] + l[4] / 2);\n"
  "  out.push('click ' + l[0] + ' ' + ((/anchor #(\\d+)\\)/.exec(details.textContent) || [0, '-'])[1]));\n"
  "  canvas.dispatchEvent(new MouseEvent('mouseleave', {bubbles: true}));\n"
  "  out.push('leave ' + (tip.hidden ? 'hidden' : 'shown'));\n"
  "  var seen = {};\n"
  "  for (var y = 0; y < canvas.clientHeight; y += 2) for (var x = 0; x < canvas.clientWidth; x += 2) { at('mousemove', x, y); seen[tipId()] = 1; }\n"
  "  var hidden = document.getElementById('hidden-labels').textContent.split(' ').filter(function (s) { return s; });\n"
  "  out.push('hidden ' + hidden.length + ' ' + hidden.filter(function (id) { return !seen[id]; }).join(','));\n"
  "  var li = document.querySelectorAll('#events li')[0];\n"
  "  var want = (/#(\\d+)/.exec(li.textContent) || [0, '-'])[1];\n"
  "  li.click();\n"
  "  out.push('event ' + want + ' ' + ((/anchor #(\\d+)\\)/.exec(document.getElementById('details').textContent) || [0, '-'])[1]));\n"
  "  document.getElementById('pointer-test').textContent = out.join(';');\n"
  "}, 0); });\n</script>\n</body>")
string(REPLACE "</body>" "${probe}" page "${page}")
file(WRITE ${DIR}/out/replay_pointer.html "${page}")
set(page_file replay_pointer.html)
open_replay_page(${DIR}/out/${page_file} "frame=${FRAME}" dom)
set(page_file replay.html)
page_element("${dom}" pointer-test pointer)
if(NOT pointer MATCHES "^hover ([0-9]+) ([0-9]+);click ([0-9]+) ([0-9]+);leave ([a-z]+);hidden ([0-9]+) ([0-9,]*);event ([0-9]+) ([0-9-]+)$")
  message(FATAL_ERROR "the pointer probe reported '${pointer}'")
endif()
# (Each if() below would reset CMAKE_MATCH_<n>: the captures are kept first.)
foreach(i RANGE 1 9)
  set(p${i} "${CMAKE_MATCH_${i}}")
endforeach()
if(NOT p1 STREQUAL p2)
  message(FATAL_ERROR "hovering the label of anchor ${p1} showed the tip of anchor ${p2}")
endif()
if(NOT p3 STREQUAL p4)
  message(FATAL_ERROR "clicking the label of anchor ${p3} selected anchor ${p4}")
endif()
if(NOT p5 MATCHES "^hidden$")
  message(FATAL_ERROR "the tip stays shown after the pointer left the canvas")
endif()
set(pointer_hidden ${p6})
if(NOT p7 STREQUAL "")
  message(FATAL_ERROR "anchors whose label found no room show no tip on hover: ${p7}")
endif()
if(NOT p8 STREQUAL p9)
  message(FATAL_ERROR "clicking the event of anchor ${p8} selected anchor ${p9}")
endif()

# 4. A screenshot.
file(REMOVE ${DIR}/screenshot.png)
execute_process(COMMAND ${CHROMIUM} ${replay_chromium_flags} --user-data-dir=${DIR}/profile-${replay_profile_tag}-shot
                        --hide-scrollbars --window-size=1320,900
                        --screenshot=${DIR}/screenshot.png "file://${DIR}/out/replay.html#frame=${FRAME}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
file(REMOVE_RECURSE ${DIR}/profile-${replay_profile_tag}-shot)
if(NOT rc EQUAL 0 OR NOT EXISTS ${DIR}/screenshot.png)
  message(FATAL_ERROR "chromium --screenshot failed (${rc}): ${err}")
endif()
file(READ ${DIR}/screenshot.png shot_head LIMIT 8 HEX)
file(SIZE ${DIR}/screenshot.png shot_size)
if(NOT shot_head STREQUAL "89504e470d0a1a0a" OR shot_size LESS 20000)
  message(FATAL_ERROR "screenshot.png is not a PNG of a drawn page (${shot_head}, ${shot_size} bytes)")
endif()

message("frame ${FRAME}: the page drew the ${expected_count} anchors of the event log (${drawn_ids}), ${edges} edges, "
        "${placed} labels without overlap (${hidden_count} hidden), ${listed} events; frame ${VIEW_FRAME}: "
        "${n_in_view} of ${n_view_all} anchors in view; all ${logged_events} events in the ${stride_frames} frames of "
        "stride 7; toggles, keys, the pointer (hover, click, ${pointer_hidden} hidden labels found by hover, an event "
        "clicked) and a screenshot (${shot_size} bytes) checked")
