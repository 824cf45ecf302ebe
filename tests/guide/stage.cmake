# `strapcal record --guide` under tmux against the device simulator (guide_tmux.sh: the steps in
# order, coverage growing, the suggestion changing, the stop by itself with a session `fit`
# accepts, the end at --duration with what is missing, TERM=dumb lines). Exit 77 = skipped (no
# tmux outside CI).
add_test(NAME guide.tmux
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/guide_tmux.sh $<TARGET_FILE:strapcal>
                 $<TARGET_FILE:strapcal-device>)
set_tests_properties(guide.tmux PROPERTIES LABELS "cli" SKIP_RETURN_CODE 77 TIMEOUT 400)
