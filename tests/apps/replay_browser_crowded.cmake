# The replay page on a crowded table, where some labels find no room:
# simulates one scene of 80 objects (`anchoring simulate --objects 80`, seen
# whole from above), runs `anchoring run --replay` on it and opens replay.html
# in headless Chromium at its last frame, on a copy of the page with a probe
# script appended. Checks that the page loads without JavaScript errors; that
# at least one label is hidden; that the placed labels lie inside the canvas
# and never overlap and every drawn anchor has a placed or a hidden label;
# that the line above the canvas counts the hidden labels; and that hovering
# each anchor at the centre of its box, above all those whose label is hidden
# (a mousemove there, the view recomputed from the page's data: the bounds of
# every table and anchor with 0.25 m margin, fitted to the 900 x 640 canvas
# and centred, map y up), shows the tip with that anchor's label text
# (`symbol: label`, `≠ truth` when wrong, `(artifact)`).
# Inputs: -DANCHORING=<program> -DMODEL=<model.json> -DDIR=<work dir> [-DCHROMIUM=<browser>]
include(${CMAKE_CURRENT_LIST_DIR}/replay_page_checks.cmake)
file(REMOVE_RECURSE ${DIR})
file(MAKE_DIRECTORY ${DIR})
run(${ANCHORING} 0 simulate --out ${DIR}/sim --scenes 1 --seed 6 --objects 80 --table-shape rectangular
    --whole-table-view --camera-height 1.8,2.0 --no-clouds --quiet)
run(${ANCHORING} 0 run ${DIR}/sim/scene_01 --model ${MODEL} --out ${DIR}/out --replay --progress-every 0 --quiet)

# The last frame (the most anchors are there once the robot has seen the
# whole table) and the label text of each of its anchors. Each string(JSON)
# parses its whole input: the frame is taken out of the page's data once.
file(READ ${DIR}/out/replay.html page)
replay_data("${page}" replay_json)
string(JSON frame_count LENGTH "${replay_json}" frames)
math(EXPR last_index "${frame_count} - 1")
string(JSON frame_json GET "${replay_json}" frames ${last_index})
string(JSON FRAME GET "${frame_json}" frame)
string(JSON anchor_count LENGTH "${frame_json}" anchors)
math(EXPR last_anchor "${anchor_count} - 1")
foreach(j RANGE ${last_anchor})
  string(JSON a GET "${frame_json}" anchors ${j})
  string(JSON id GET "${a}" id)
  string(JSON symbol GET "${a}" symbol)
  string(JSON label GET "${a}" label)
  string(JSON truth ERROR_VARIABLE no_truth GET "${a}" truth)
  string(JSON artifact ERROR_VARIABLE no_artifact GET "${a}" artifact)
  if(no_truth)
    set(truth "")
  endif()
  set(text "${symbol}")
  if(NOT label STREQUAL "")
    string(APPEND text ": ${label}")
  endif()
  if(NOT no_artifact AND artifact)
    string(APPEND text " (artifact)")
  elseif(NOT truth STREQUAL "" AND NOT label STREQUAL "" AND NOT truth STREQUAL label)
    string(APPEND text " ≠ ${truth}")
  endif()
  set(text_${id} "${text}")
endforeach()

if(NOT CHROMIUM)
  find_program(CHROMIUM NAMES chromium chromium-browser google-chrome)
endif()
if(NOT CHROMIUM)
  message("SKIP: no chromium found; the crowded replay page was written but not opened in a browser")
  return()
endif()

string(CONCAT probe
  "<div id=\"hover-test\"></div><script>\n"
  "window.addEventListener('load', function () { setTimeout(function () {\n"
  "  var canvas = document.getElementById('view'), tip = document.getElementById('tip'), r = canvas.getBoundingClientRect();\n"
  "  var data = JSON.parse(document.getElementById('replay-data').textContent), W = 900, H = 640;\n"
  "  var minx = Infinity, miny = Infinity, maxx = -Infinity, maxy = -Infinity;\n"
  "  function grow(p) { minx = Math.min(minx, p[0]); maxx = Math.max(maxx, p[0]); miny = Math.min(miny, p[1]); maxy = Math.max(maxy, p[1]); }\n"
  "  data.frames.forEach(function (f) { f.table.forEach(grow); f.anchors.forEach(function (a) { a.corners.forEach(grow); }); });\n"
  "  minx -= 0.25; miny -= 0.25; maxx += 0.25; maxy += 0.25;\n"
  "  var s = Math.min(W / (maxx - minx), H / (maxy - miny)), ox = (W - (maxx - minx) * s) / 2, oy = (H - (maxy - miny) * s) / 2;\n"
  "  var n = +document.getElementById('drawn').getAttribute('data-frame');\n"
  "  var frame = data.frames.filter(function (f) { return f.frame === n; })[0];\n"
  "  var drawn = document.getElementById('drawn').textContent.split(' ').filter(function (x) { return x; });\n"
  "  document.getElementById('hover-test').textContent = drawn.map(function (id) {\n"
  "    var a = frame.anchors.filter(function (a) { return String(a.id) === id; })[0], x = 0, y = 0;\n"
  "    a.corners.forEach(function (p) { x += p[0] / a.corners.length; y += p[1] / a.corners.length; });\n"
  "    canvas.dispatchEvent(new MouseEvent('mousemove', {clientX: r.left + ox + (x - minx) * s,\n"
  "                                                      clientY: r.top + H - oy - (y - miny) * s, bubbles: true}));\n"
  "    return id + '=' + (tip.hidden ? '(no tip)' : tip.textContent.split('\\n')[0]);\n"
  "  }).join('|');\n"
  "}, 0); });\n</script>\n</body>")
string(FIND "${page}" "</body>" at REVERSE)
string(SUBSTRING "${page}" 0 ${at} head)
math(EXPR after "${at} + 7")
string(SUBSTRING "${page}" ${after} -1 tail)
file(WRITE ${DIR}/out/replay_hover.html "${head}${probe}${tail}")

open_replay_page(${DIR}/out/replay_hover.html "frame=${FRAME}" dom)
if(dom STREQUAL "")
  return()
endif()
page_element("${dom}" drawn drawn)
string(REPLACE " " ";" drawn_ids "${drawn}")
list(SORT drawn_ids COMPARE NATURAL)
list(LENGTH drawn_ids drawn_count)
if(NOT drawn_count EQUAL anchor_count)
  message(FATAL_ERROR "frame ${FRAME}: the page drew ${drawn_count} anchors, the frame has ${anchor_count}")
endif()

# Hidden labels: some; the placed ones inside the canvas and disjoint; every
# drawn anchor placed or hidden.
page_element("${dom}" hidden-labels hidden)
string(REPLACE " " ";" hidden_ids "${hidden}")
list(LENGTH hidden_ids hidden_count)
if(hidden_count EQUAL 0)
  message(FATAL_ERROR "frame ${FRAME} (${anchor_count} anchors): no label hidden; the table is not crowded enough")
endif()
page_element("${dom}" labels labels)
check_placed_labels(${FRAME} "${labels}" label_ids placed)
set(labelled ${label_ids} ${hidden_ids})
list(SORT labelled COMPARE NATURAL)
if(NOT "${labelled}" STREQUAL "${drawn_ids}")
  message(FATAL_ERROR "frame ${FRAME}: placed [${label_ids}] and hidden [${hidden_ids}] labels are not the drawn anchors")
endif()

# The line above the canvas counts them.
page_element("${dom}" info info)
if(NOT info MATCHES "; ([0-9]+) labels? without room \\(hover to see\\)$")
  message(FATAL_ERROR "frame ${FRAME}: the line above the canvas does not count the hidden labels: '${info}'")
endif()
if(NOT CMAKE_MATCH_1 EQUAL hidden_count)
  message(FATAL_ERROR "frame ${FRAME}: the line above the canvas counts ${CMAKE_MATCH_1} hidden labels, "
                      "#hidden-labels lists ${hidden_count}")
endif()

# Hovering each anchor at its centre shows its label: the hidden ones' only
# way to be read, and every other one too (no label covers a centre, and of
# the boxes under the pointer the one whose centre it is wins).
page_element("${dom}" hover-test hovered)
string(REPLACE "|" ";" hovered "${hovered}")
list(LENGTH hovered hovered_count)
if(NOT hovered_count EQUAL anchor_count)
  message(FATAL_ERROR "the hover probe reported ${hovered_count} anchors for ${anchor_count} drawn: ${hovered}")
endif()
set(wrong "")
set(wrong_hidden 0)
foreach(entry IN LISTS hovered)
  if(NOT entry MATCHES "^([0-9]+)=(.*)$")
    message(FATAL_ERROR "the hover probe reported '${entry}'")
  endif()
  set(id ${CMAKE_MATCH_1})
  set(shown "${CMAKE_MATCH_2}")
  if(NOT DEFINED text_${id})
    message(FATAL_ERROR "the page drew anchor ${id}, which frame ${FRAME} of the data does not hold")
  endif()
  if(NOT shown STREQUAL "${text_${id}}")
    set(what "anchor ${id}")
    list(FIND hidden_ids ${id} at)
    if(at GREATER -1)
      set(what "anchor ${id} (label hidden)")
      math(EXPR wrong_hidden "${wrong_hidden} + 1")
    endif()
    list(APPEND wrong "${what}: expected '${text_${id}}', the tip shows '${shown}'")
  endif()
endforeach()
if(wrong)
  list(LENGTH wrong n)
  string(REPLACE ";" "\n  " wrong "${wrong}")
  message(FATAL_ERROR "frame ${FRAME}: hovering ${n} of the ${anchor_count} anchors at their centre does not show "
                      "their label (${wrong_hidden} of the ${hidden_count} whose label is hidden):\n  ${wrong}")
endif()
message("frame ${FRAME}: ${anchor_count} anchors, ${placed} labels placed without overlap, ${hidden_count} hidden (counted "
        "above the canvas); hovering each anchor at its centre shows its label in the tip")
