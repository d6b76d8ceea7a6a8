# `ctest -L cli`: the command line of every example, run as a user would
# (cli_case.sh): the exit code, the one line on stderr naming the problem, and
# no output file left behind. Included from CMakeLists.txt.
set(cli_dir ${CMAKE_CURRENT_BINARY_DIR}/cli)
set(cli_case sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_case.sh)
file(MAKE_DIRECTORY ${cli_dir})

# rlc_cli_case(<name> <exit> <regex> <out-dir|-> <target> [args...])
function(rlc_cli_case name code regex out target)
  if(NOT TARGET ${target})
    return()
  endif()
  add_test(NAME cli.${name} COMMAND ${cli_case} ${code} ${regex} ${out} $<TARGET_FILE:${target}>
                                    ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 60)
endfunction()

# A scenario file with one value changed: <cli_dir>/<name>.toml.
set(cli_head "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = 70.0\n")
function(rlc_cli_scenario name body)
  file(WRITE ${cli_dir}/${name}.toml "${cli_head}${body}\n")
endfunction()

# --help: usage on stdout, exit 0, for every example.
foreach(exe gait_trajectory paper_reproduction patient_sweep rope_tensions plc_loop plc_probe mujoco_plant
            virtual_s7_1200)
  rlc_cli_case(${exe}.help 0 "Usage: ${exe}" - ${exe} --help)
endforeach()

# Typed and ranged flags.
set(pr paper_reproduction)
set(o ${cli_dir}/out)
rlc_cli_case(${pr}.cycles_not_a_number 2 "--cycles: '5x' is not a number" ${o}/a ${pr} --cycles 5x --out ${o}/a)
rlc_cli_case(${pr}.cycles_zero 2 "--cycles: 0 is outside \\[1, 100000\\]" ${o}/b ${pr} --cycles 0 --out ${o}/b)
rlc_cli_case(${pr}.cycles_above_range 2 "--cycles: 100001 is outside" ${o}/c ${pr} --cycles 100001 --out ${o}/c)
rlc_cli_case(${pr}.preset_unknown 2 "--preset: fast not in" ${o}/d ${pr} --preset fast --out ${o}/d)
rlc_cli_case(${pr}.mass_negative 2 "--mass-kg: -3 is outside \\[20, 200\\]" ${o}/e ${pr} --mass-kg -3 --out ${o}/e)
rlc_cli_case(${pr}.height_nan 2 "--height-m: nan is outside" ${o}/f ${pr} --height-m nan --out ${o}/f)
rlc_cli_case(${pr}.unknown_flag 2 "--bogus" ${o}/g ${pr} --bogus --out ${o}/g)
rlc_cli_case(${pr}.missing_scenario 2 "nope.toml" ${o}/h ${pr} --scenario ${cli_dir}/nope.toml --out ${o}/h)
rlc_cli_case(${pr}.trace_every_zero 2 "--trace-every: 0 is outside \\[1, 1000000000\\]" ${o}/t1 ${pr} --trace-every 0 --out ${o}/t1)
rlc_cli_case(${pr}.trace_every_text 2 "--trace-every: '1x' is not a number" ${o}/t2 ${pr} --trace-every 1x --out ${o}/t2)
rlc_cli_case(${pr}.trace_every_and_no_trace 2 "--trace-every excludes --no-trace" ${o}/t3 ${pr} --no-trace --trace-every 5 --out ${o}/t3)
rlc_cli_case(${pr}.validate 0 "^format_version = 1" ${o}/i ${pr} --validate --cycles 3 --out ${o}/i)
rlc_cli_case(gait_trajectory.samples_not_a_number 2 "--samples: '5x' is not a number" ${o}/j gait_trajectory --samples 5x --out ${o}/j)
rlc_cli_case(gait_trajectory.samples_huge 2 "--samples: 99999999999 is outside \\[2, 1000000\\]" ${o}/k gait_trajectory --samples 99999999999 --out ${o}/k)
rlc_cli_case(gait_trajectory.samples_one 2 "--samples: 1 is outside" ${o}/l gait_trajectory --samples 1 --out ${o}/l)
rlc_cli_case(gait_trajectory.validate 0 "^format_version = 1" - gait_trajectory --validate)
rlc_cli_case(patient_sweep.cycles_text 2 "--cycles: 'abc' is not a number" - patient_sweep --cycles abc)
rlc_cli_case(plc_loop.port_above_range 2 "--port: 70000 is outside" - plc_loop --port 70000)
rlc_cli_case(plc_loop.rack_above_range 2 "--rack: 9 is outside \\[0, 7\\]" - plc_loop --rack 9)
rlc_cli_case(plc_loop.max_late_above_range 2 "--max-late-s: 60.001 is outside \\[0, 60\\]" - plc_loop --max-late-s 60.001)
rlc_cli_case(plc_loop.max_late_nan 2 "--max-late-s: nan is outside" - plc_loop --max-late-s nan)
rlc_cli_case(plc_loop.max_deadline_misses_moved 2 "--max-deadline-misses moved to --max-late-s" - plc_loop --max-deadline-misses 3)
rlc_cli_case(plc_loop.same_db 2 "transport.s7.feedback_db = 100: must differ from transport.s7.command_db" - plc_loop --db-command 100 --db-feedback 100)
rlc_cli_case(rope_tensions.t_max_above_range 2 "--t-max-n: 1e9 is outside" ${o}/m rope_tensions --t-max-n 1e9 --out ${o}/m)
rlc_cli_case(mujoco_plant.cycles_zero 2 "--cycles: 0 is outside" - mujoco_plant --cycles 0)
set(vs virtual_s7_1200)
rlc_cli_case(${vs}.scan_zero 2 "--scan-ms: 0 is outside \\[0.5, 100\\]" - ${vs} --scan-ms 0)
rlc_cli_case(${vs}.job_median_text 2 "--job-median-ms: '5x' is not a number" - ${vs} --job-median-ms 5x)
rlc_cli_case(${vs}.tail_above_one 2 "--tail-probability: 1.5 is outside" - ${vs} --tail-probability 1.5)
rlc_cli_case(${vs}.consistency_above_block 2 "--consistency-bytes: 70000 is outside" - ${vs} --consistency-bytes 70000)
rlc_cli_case(${vs}.same_db 2 "--db-command and --db-feedback are equal" - ${vs} --db-command 7 --db-feedback 7)
rlc_cli_case(${vs}.missing_scenario 2 "nope.toml" - ${vs} --scenario ${cli_dir}/nope.toml)
rlc_cli_case(${vs}.port_zero 2 "--port: 0 is outside" - ${vs} --port 0)

# Output folders that cannot be used: the path and the OS reason, before simulating.
rlc_cli_case(${pr}.out_proc 2 "cannot create output folder '/proc/x': No such file or directory" - ${pr} --out /proc/x)
rlc_cli_case(${pr}.out_is_a_file 2 "output folder '/etc/hostname'" - ${pr} --out /etc/hostname)
# An empty --out: add_test keeps the quoted "" (a function's ${ARGN} would drop it).
foreach(exe ${pr} gait_trajectory)
  add_test(NAME cli.${exe}.out_empty
           COMMAND ${cli_case} 2 "cannot use output folder '': No such file or directory" -
                   $<TARGET_FILE:${exe}> --out "")
  set_tests_properties(cli.${exe}.out_empty PROPERTIES LABELS cli TIMEOUT 60)
endforeach()
rlc_cli_case(gait_trajectory.out_proc 2 "output folder '/proc/x'" - gait_trajectory --out /proc/x)
rlc_cli_case(rope_tensions.out_proc 2 "output folder '/proc/x'" - rope_tensions --out /proc/x)
rlc_cli_case(mujoco_plant.mjcf_proc 2 "output folder '/proc/x'" - mujoco_plant --mjcf /proc/x/leg.xml)

# Physical limits of the scenario (Scenario::validate_plausibility): file:line:col, key, reason.
set(ctl "[controller]\ntype = \"rlc\"\n[controller.rlc]\n")
set(dst "[disturbance]\ntype = \"step\"\n")
rlc_cli_scenario(omega_1e6 "[trajectory]\npreset = \"paper\"\nomega_rad_s = 1e6")
rlc_cli_scenario(omega_1e-9 "[trajectory]\npreset = \"paper\"\nomega_rad_s = 1e-9")
rlc_cli_scenario(speed_1e-9 "[trajectory]\npreset = \"paper\"\nspeed_factor = 1e-9")
rlc_cli_scenario(kp_1e308 "${ctl}kp = [1e308, 10.0]")
rlc_cli_scenario(gravity_1e5 "gravity_m_s2 = 1e5")
rlc_cli_scenario(noise_1e308 "${dst}[disturbance.noise]\nposition_sigma_rad = [1e308, 0.0]")
rlc_cli_scenario(disturbance_1e308 "${dst}[disturbance.step]\namplitude_nm = [1e308, 0.0]")
rlc_cli_scenario(max_dt_1e9 "${ctl}max_dt_s = 1e9")
rlc_cli_scenario(same_db "[transport]\nkind = \"stub\"\n[transport.s7]\ncommand_db = 7\nfeedback_db = 7")
foreach(case "omega_1e6;trajectory.omega_rad_s"
             "omega_1e-9;trajectory.omega_rad_s"
             "speed_1e-9;trajectory.speed_factor"
             "kp_1e308;controller.rlc.kp\\[0\\]"
             "gravity_1e5;patient.gravity_m_s2"
             "noise_1e308;disturbance.noise.position_sigma_rad\\[0\\]"
             "disturbance_1e308;disturbance.step.amplitude_nm\\[0\\]"
             "max_dt_1e9;controller.rlc.max_dt_s"
             "same_db;transport.s7.feedback_db")
  list(GET case 0 name)
  list(GET case 1 key)
  rlc_cli_case(${pr}.scenario_${name} 2 "${name}.toml:[0-9]+:[0-9]+: ${key}.*must" ${o}/s_${name}
               ${pr} --scenario ${cli_dir}/${name}.toml --out ${o}/s_${name})
endforeach()
rlc_cli_case(patient_sweep.scenario_omega_1e6 2 "omega_1e6.toml:[0-9]+:[0-9]+: trajectory.omega_rad_s" - patient_sweep --scenario ${cli_dir}/omega_1e6.toml)
# 10 ms scenarios: the built-in 3 ms late window (session.max_late_s) is under
# one of their periods; the [session] key or --max-late-s gives one.
rlc_cli_scenario(ten_ms "[controller]\ntype = \"rlc\"\n[controller.rlc]\nlearning_lead_s = 0.008\n[simulation]\ndt_s = 0.01\n[safety]\nmax_stale_s = 0.02\nhold_last_command_s = 0.02\nmax_write_failure_s = 0.02\n[session]\nmax_late_s = 0.01")
rlc_cli_scenario(ten_ms_default_late "[controller]\ntype = \"rlc\"\n[controller.rlc]\nlearning_lead_s = 0.008\n[simulation]\ndt_s = 0.01\n[safety]\nmax_stale_s = 0.02\nhold_last_command_s = 0.02\nmax_write_failure_s = 0.02")
rlc_cli_case(plc_loop.late_window_under_a_period 2 "session.max_late_s = 0.0030000000000000001: is shorter than one period \\(simulation.dt_s = 0.01 s\\)" - plc_loop --scenario ${cli_dir}/ten_ms_default_late.toml)
rlc_cli_case(plc_loop.late_window_under_a_period_given 2 "--max-late-s = 0.0050000000000000001: is shorter than one period" - plc_loop --scenario ${cli_dir}/ten_ms.toml --max-late-s 0.005)
rlc_cli_case(plc_loop.late_window_one_period_starts 0 "done" - plc_loop --scenario ${cli_dir}/ten_ms.toml --cycles 1)
# The [session] table: read from the file, overridden by the flags, checked.
rlc_cli_case(plc_loop.session_key_read 0 "^max_late_s = 0\\.01 " - plc_loop --scenario ${cli_dir}/ten_ms.toml --validate)
rlc_cli_case(plc_loop.session_flag_overrides_the_key 0 "^ramp_s = 2\\.5 " - plc_loop --scenario ${cli_dir}/ten_ms.toml --ramp-s 2.5 --validate)
rlc_cli_scenario(ramp_zero "[session]\nramp_s = 0.0")
rlc_cli_case(plc_loop.session_ramp_zero_refused 2 "ramp_zero.toml:[0-9]+:[0-9]+: session.ramp_s = 0: must be > 0" - plc_loop --scenario ${cli_dir}/ramp_zero.toml)
rlc_cli_scenario(guidance_above_one "[session]\nguidance = 1.5")
rlc_cli_case(plc_loop.session_guidance_above_one_refused 2 "session.guidance = 1.5: must lie in \\[0, 1\\]" - plc_loop --scenario ${cli_dir}/guidance_above_one.toml)
rlc_cli_scenario(session_unknown_key "[session]\nramp = 2.0")
rlc_cli_case(plc_loop.session_unknown_key_refused 2 "session_unknown_key.toml:[0-9]+:[0-9]+: .*ramp" - plc_loop --scenario ${cli_dir}/session_unknown_key.toml)
# A tool never runs part of a scenario: the one-leg tools refuse two legs.
foreach(exe paper_reproduction patient_sweep rope_tensions mujoco_plant)
  rlc_cli_case(${exe}.two_legs_refused 2 "bilateral.toml' is a two-leg scenario .*this tool runs one leg" - ${exe} --scenario ${PROJECT_SOURCE_DIR}/examples/scenarios/bilateral.toml)
endforeach()
# The gait is the two legs' one gait: gait_trajectory takes either.
rlc_cli_case(gait_trajectory.two_legs_one_gait 0 "^format_version = 1" - gait_trajectory --scenario ${PROJECT_SOURCE_DIR}/examples/scenarios/bilateral.toml --validate)
rlc_cli_case(plc_loop.scenario_same_db 2 "same_db.toml:[0-9]+:[0-9]+: transport.s7.feedback_db" - plc_loop --scenario ${cli_dir}/same_db.toml)
rlc_cli_case(gait_trajectory.scenario_speed 2 "speed_1e-9.toml:[0-9]+:[0-9]+: trajectory.speed_factor" ${o}/n gait_trajectory --scenario ${cli_dir}/speed_1e-9.toml --out ${o}/n)

# A run that diverges (gains inside their bounds, torque unbounded: the RLC
# feedback is far past the 1 kHz loop's stability): exit 1, one line with the
# time, the cycle and the cause, nothing written.
rlc_cli_scenario(diverges "[controller]\ntype = \"rlc\"\n[controller.rlc]\nks = [10000.0, 10000.0]\nlambda = [1000.0, 1000.0]\ntau_max_nm = [inf, inf]\nk_max_nm = [inf, inf]\n[controller.pd]\ngains = \"explicit\"\nkp = [10.0, 10.0]\nkd = [20.0, 20.0]")
rlc_cli_case(${pr}.diverged_run 1 "RLC run diverged at t = [0-9.]+ s \\(gait cycle 1\\): the plant state left the finite numbers" ${o}/div ${pr} --scenario ${cli_dir}/diverges.toml --cycles 2 --out ${o}/div)
rlc_cli_case(patient_sweep.diverged_run 1 "patient 1.60 m, 35.0 kg\\) RLC run diverged at t = " - patient_sweep --scenario ${cli_dir}/diverges.toml --cycles 1)
rlc_cli_case(rope_tensions.diverged_run 1 "RLC run diverged at t = " ${o}/div2 rope_tensions --scenario ${cli_dir}/diverges.toml --cycles 2 --out ${o}/div2)

# A full filesystem: exit 2, nothing that looks complete.
if(TARGET ${pr})
  add_test(NAME cli.${pr}.full_disk COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_full_disk.sh
                                            $<TARGET_FILE:${pr}> ${cli_dir})
  set_tests_properties(cli.${pr}.full_disk PROPERTIES LABELS cli TIMEOUT 60)
  # Long runs: a folder too small is refused before simulating;
  # --trace-every N and --no-trace thin the trace and summary.json says so.
  add_test(NAME cli.${pr}.no_room COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_no_room.sh
                                          $<TARGET_FILE:${pr}> ${cli_dir})
  add_test(NAME cli.${pr}.trace_every COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_trace.sh every
                                              $<TARGET_FILE:${pr}> ${cli_dir})
  add_test(NAME cli.${pr}.no_trace COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_trace.sh none
                                           $<TARGET_FILE:${pr}> ${cli_dir})
  set_tests_properties(cli.${pr}.no_room cli.${pr}.trace_every cli.${pr}.no_trace
                       PROPERTIES LABELS cli TIMEOUT 60)
endif()
# plc_loop runs both legs of a bilateral scenario (the cycle table has a leg
# column), and refuses what a two-leg session cannot honour.
rlc_cli_case(plc_loop.two_legs_train 0 "^ +2  right  training " - plc_loop --scenario ${PROJECT_SOURCE_DIR}/examples/scenarios/bilateral.toml --cycles 2 --ramp-s 1)
rlc_cli_scenario(two_legs_predicted "[patient.left]\nmass_kg = 65.0\n[patient.right]\n[loop]\nprediction_horizon_s = 0.002")
rlc_cli_case(plc_loop.two_legs_prediction_refused 2 "loop.prediction_horizon_s = 0.002: the state predictor models one leg" - plc_loop --scenario ${cli_dir}/two_legs_predicted.toml)
