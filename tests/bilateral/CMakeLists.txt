# Bilateral tests (label bilateral): both legs on one loop, one PLC block,
# the two-leg stub PLC, per-leg scenarios and profiles.
if(TARGET rlc::scenario)
  rlc_add_test(test_bilateral SOURCES test_bilateral.cpp LABELS bilateral LIBS rlc::scenario)
  target_compile_definitions(test_bilateral PRIVATE RLC_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
  # The 20-cycle RLC and PD runs of both legs: -O2 in every build, assertions stay on.
  target_compile_options(test_bilateral PRIVATE ${RLC_OPTIMISED})
endif()

# The bilateral example end to end: per-leg cycle-20 RMS of RLC ≤ 5 % of PD's
# (read back from its summary.json), and its four plots.
find_program(RLC_GNUPLOT gnuplot)
if(TARGET bilateral AND RLC_GNUPLOT)
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/bilateral_example)
  set(_check "import json,sys; d=json.load(open(sys.argv[1]))['legs']; r=[(s,j,c['rlc_rms_rad'][j]/c['pd_rms_rad'][j]) for s in ('left','right') for c in [d[s]['cycles'][19]] for j in (0,1)]; print(r); sys.exit(0 if all(x<=0.05 for _,_,x in r) else 1)")
  add_test(NAME bilateral.example
           COMMAND sh -c "rm -rf '${_dir}' && '$<TARGET_FILE:bilateral>' --cycles 20 --out '${_dir}' | grep -q 'right leg, cycle 20' && python3 -c \"${_check}\" '${_dir}/summary.json' && '${RLC_GNUPLOT}' -e \"dir='${_dir}'\" '${PROJECT_SOURCE_DIR}/examples/plots/bilateral.gp' && for p in left_error right_error left_rms right_rms; do test -s '${_dir}/'$p.png || exit 1; done")
  set_tests_properties(bilateral.example PROPERTIES LABELS bilateral)
  add_test(NAME bilateral.example.refuses_one_leg_scenario
           COMMAND sh -c "'$<TARGET_FILE:bilateral>' --scenario '${PROJECT_SOURCE_DIR}/examples/scenarios/default.toml' --out '${_dir}_refused' 2>&1 >/dev/null | grep -q 'not a bilateral scenario' && ! test -e '${_dir}_refused'")
  set_tests_properties(bilateral.example.refuses_one_leg_scenario PROPERTIES LABELS bilateral)
endif()
