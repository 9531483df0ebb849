# Tests of the command-line apps as a user runs them (label `apps`).
set(RUN_APP ${CMAKE_CURRENT_SOURCE_DIR}/cmake/run_app.cmake)
set(SCENARIOS ${PROJECT_SOURCE_DIR}/data/scenarios)
set(APP_OUT ${CMAKE_CURRENT_BINARY_DIR}/app_out)
file(MAKE_DIRECTORY ${APP_OUT})

function(flexlink_app_test name)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} ${ARGN} -P ${RUN_APP})
  set_tests_properties(${name} PROPERTIES LABELS apps)
endfunction()

foreach(app flexsim flexmodes flextraj)
  flexlink_app_test(app.${app}.help -DCMD=$<TARGET_FILE:${app}> -DARGS=--help -DSTDOUT_REGEX=usage:)
  flexlink_app_test(app.${app}.version -DCMD=$<TARGET_FILE:${app}> -DARGS=--version
                    "-DSTDOUT_REGEX=${app} \\(flexlink\\) ${PROJECT_VERSION}")
  flexlink_app_test(app.${app}.bad_option -DCMD=$<TARGET_FILE:${app}> -DARGS=--frobnicate -DEXPECT_RC=2
                    -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=unknown option --frobnicate")
  flexlink_app_test(app.${app}.missing_file -DCMD=$<TARGET_FILE:${app}> -DARGS=no_such.yaml -DEXPECT_RC=2
                    -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=no_such.yaml")
endforeach()

# flexmodes prints the published De Luca-Panzer frequencies 4.05, 12.34, 22.87 Hz (seed 003).
flexlink_app_test(app.flexmodes.deluca_panzer -DCMD=$<TARGET_FILE:flexmodes>
  -DARGS=${SCENARIOS}/deluca_panzer_2008.yaml
  "-DSTDOUT_REGEX=link,mode,omega_rad_s,freq_hz\n1,1,[0-9.]+,4\\.05[0-9]*\n1,2,[0-9.]+,12\\.34[0-9]*\n1,3,[0-9.]+,22\\.87[0-9]*\n")

# Every shipped scenario simulates and writes its CSV with the summary on stderr.
file(GLOB shipped ${SCENARIOS}/*.yaml)
foreach(s ${shipped})
  get_filename_component(stem ${s} NAME_WE)
  flexlink_app_test(app.flexsim.scenario.${stem} -DCMD=$<TARGET_FILE:flexsim> "-DARGS=${s}|-o|${APP_OUT}/${stem}.csv"
                    -DMUST_EXIST=${APP_OUT}/${stem}.csv "-DSTDERR_REGEX=^Simulated '")
endforeach()

# Every malformed scenario: exit 2, one line naming the file, no output file written.
file(GLOB malformed ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/malformed/*.yaml)
foreach(s ${malformed})
  get_filename_component(stem ${s} NAME_WE)
  flexlink_app_test(app.flexsim.malformed.${stem} -DCMD=$<TARGET_FILE:flexsim>
                    "-DARGS=${s}|-o|${APP_OUT}/malformed_${stem}.csv" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
                    "-DSTDERR_REGEX=${stem}.yaml:[0-9]+:[0-9]+: " -DMUST_NOT_EXIST=${APP_OUT}/malformed_${stem}.csv)
endforeach()

# The installed package works for a consumer: install into a scratch prefix, then configure, build
# and run tests/packaging against it with find_package(flexlink).
add_test(NAME packaging.find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/packaging
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/packaging -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/packaging_test.cmake)
set_tests_properties(packaging.find_package PROPERTIES LABELS packaging TIMEOUT 600 FIXTURES_SETUP flexlink_installed)

# The examples (examples/NN_*.cpp) built against that installed package, then each run from a scratch folder.
set(EXAMPLES_BUILD ${CMAKE_CURRENT_BINARY_DIR}/examples)
add_test(NAME examples.build
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/examples -DWORK_DIR=${EXAMPLES_BUILD}
          -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/packaging/prefix -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/examples_build.cmake)
set_tests_properties(examples.build PROPERTIES LABELS packaging TIMEOUT 600 FIXTURES_REQUIRED flexlink_installed
                                               FIXTURES_SETUP flexlink_examples)
file(GLOB example_sources ${PROJECT_SOURCE_DIR}/examples/[0-9][0-9]_*.cpp)
foreach(src ${example_sources})
  get_filename_component(stem ${src} NAME_WE)
  add_test(NAME examples.${stem} COMMAND ${EXAMPLES_BUILD}/example_${stem} WORKING_DIRECTORY ${EXAMPLES_BUILD})
  set_tests_properties(examples.${stem} PROPERTIES LABELS packaging TIMEOUT 300 FIXTURES_REQUIRED flexlink_examples)
endforeach()

# A failure while running: exit 1, one line with the simulated time, no CSV.
flexlink_app_test(app.flexsim.solver_failure -DCMD=$<TARGET_FILE:flexsim>
                  "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/solver_failure.yaml|-o|${APP_OUT}/solver_failure.csv"
                  -DEXPECT_RC=1 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=CV_TOO_MUCH_WORK.* at t = [0-9.e+-]+ s\n$"
                  -DMUST_NOT_EXIST=${APP_OUT}/solver_failure.csv)

# flexmodes options (issue #3): the Feliu tip zero pair ±35.68 (non-minimum phase), shapes, Bode, bad input.
flexlink_app_test(app.flexmodes.feliu_tip_zeros -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/feliu_two_mass_1992.yaml|--transfer|tip"
  "-DSTDOUT_REGEX=\nzero,-35\\.6[0-9]+,0\nzero,35\\.6[0-9]+,0\n.*mass2_zero,35\\.6[0-9]+,0\nmass2_zero,-35\\.6[0-9]+,0\n")
flexlink_app_test(app.flexmodes.shapes -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|--shapes|11"
  "-DSTDOUT_REGEX=^x,phi1,phi2,phi3\n0,.*\n0\\.(7|69999[0-9]*),[-0-9.e]+,[-0-9.e]+,[-0-9.e]+\n$")
flexlink_app_test(app.flexmodes.bode -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|--bode|hub|--from|0.5|--to|50|--points|20|-o|${APP_OUT}/bode.csv"
  -DMUST_EXIST=${APP_OUT}/bode.csv)
flexlink_app_test(app.flexmodes.point_outside_link -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|--transfer|point:0.9" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
  "-DSTDERR_REGEX=point:0.9.*must lie in \\(0, 0.7\\]")
flexlink_app_test(app.flexmodes.exclusive_options -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|--transfer|hub|--shapes|5" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
  "-DSTDERR_REGEX=exclusive")
# --fast-poles (issue #12): the two-time-scale law's fast closed-loop poles over a 3 × 3 grid (from −π to π/3), and refused
# for a scenario without that controller.
flexlink_app_test(app.flexmodes.fast_poles -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/two_link_two_time_scale.yaml|--fast-poles|3"
  "-DSTDOUT_REGEX=^theta1,theta2,re1,im1,re2,im2,re3,im3,re4,im4,re5,im5,re6,im6,re7,im7,re8,im8\n-3\\.14159[0-9]*,-3\\.14159[0-9]*,.*\n1\\.047[0-9]*,1\\.047[0-9]*,[^\n]*\n$")
flexlink_app_test(app.flexmodes.fast_poles_needs_the_law -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/default.yaml|--fast-poles|3" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
  "-DSTDERR_REGEX=--fast-poles needs a scenario whose controller is of type two_time_scale")

# Contact (issue #13): RALF on the wall writes the contact flag, the normal force and the gap, with a contact
# sentence in the summary; flexmodes --contact lists the fast frequencies of (14) free and on the wall (the free
# 288.1 and 326.6 rad/s are two of Rocco-Book's four); a tip that starts off a surface it is said to touch is
# refused with the gap, and no CSV is written.
flexlink_app_test(app.flexsim.ralf_wall_contact -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${SCENARIOS}/ralf_wall_contact.yaml|-o|-"
  "-DSTDOUT_REGEX=^t,theta1,theta2,[^\n]*,tip_x,tip_y,contact,lambda1,gap1\n0,1\.766[^\n]*,1,1214\.[0-9]+,0\n"
  "-DSTDERR_REGEX=Contact \\(partitioned ODE on CVODE\\): surface 1 'wall' \\(start on it\\), normal force [0-9.]+ to 1215 N; no make or break")
flexlink_app_test(app.flexmodes.contact -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/ralf_wall_contact.yaml|--contact"
  "-DSTDOUT_REGEX=^mode,free_rad_s,contact_rad_s,free_hz,contact_hz\n1,288\.1[0-9]*,255\.7[0-9]*,[^\n]*\n2,326\.5[0-9]*,317\.6")
flexlink_app_test(app.flexmodes.contact_needs_a_surface -DCMD=$<TARGET_FILE:flexmodes>
  "-DARGS=${SCENARIOS}/ralf_rocco_book.yaml|--contact" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
  "-DSTDERR_REGEX=no contact surface with in_contact: true")
flexlink_app_test(app.flexsim.contact_off_the_surface -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/contact_off_the_surface.yaml|-o|${APP_OUT}/contact_off.csv"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON -DMUST_NOT_EXIST=${APP_OUT}/contact_off.csv
  "-DSTDERR_REGEX=contact.surfaces\\[0\\] 'wall': in_contact, but the tip starts 0.01 m behind it \\(gap -0.01 m")

flexlink_app_test(app.flexsim.contact_out_of_reach -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/contact_out_of_reach.yaml|-o|${APP_OUT}/contact_out_of_reach.csv"
  -DMUST_EXIST=${APP_OUT}/contact_out_of_reach.csv
  "-DSTDERR_REGEX=surface 1 'wall' NOTE: it is 10 m from joint 1, beyond the arm's reach of 6.096 m \\(straight links\\): the tip can never touch it")

# Rocco-Book's force step (Fig. 5) from the scenario: the controller in the summary, the force range from the rest
# force 36.55 N (with the inverse response below it, to 36.27 N) to the 50 N set point and its overshoot.
flexlink_app_test(app.flexsim.ralf_force_step -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${SCENARIOS}/ralf_force_step.yaml|-o|${APP_OUT}/ralf_force_step_check.csv" -DMUST_EXIST=${APP_OUT}/ralf_force_step_check.csv
  "-DSTDERR_REGEX=controller: force/position \\(Rocco-Book; position loops 30 rad/s, damping 0.6; force loop K_I 30 to 50 N; fast control on, sampled at 5000 Hz\\).*normal force 36.2[0-9]* to 51.2[0-9]* N; no make or break")

# Figs. 5-6 on the seed's chord angles: the fast law placed under the slow PD holds the wall and takes λ from the rest
# 31.8 N (the inverse start to 30.3 N) to 50 N.
flexlink_app_test(app.flexsim.ralf_force_step_chord -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${SCENARIOS}/ralf_force_step_chord.yaml|-o|${APP_OUT}/ralf_force_step_chord.csv" -DMUST_EXIST=${APP_OUT}/ralf_force_step_chord.csv
  "-DSTDERR_REGEX=fast control on, placed under the slow PD; PD on the chord angles, sampled at 5000 Hz\\).*normal force 30.3[0-9]* to 53.6[0-9]* N; no make or break")

# flextraj (issue #5): the De Luca-Panzer plan at level 1.2 N m with its summary, and bad input.
flexlink_app_test(app.flextraj.deluca_panzer -DCMD=$<TARGET_FILE:flextraj>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|-o|${APP_OUT}/dp_traj.csv" -DMUST_EXIST=${APP_OUT}/dp_traj.csv
  "-DSTDERR_REGEX=smooth bang-bang.*duration 2 s, peak torque 1.2 N m.*T_min = 1.446.*residual/peak")
flexlink_app_test(app.flextraj.feliu_wiener -DCMD=$<TARGET_FILE:flextraj>
  "-DARGS=${SCENARIOS}/feliu_wiener_1992.yaml|-o|${APP_OUT}/feliu_wiener.csv" -DMUST_EXIST=${APP_OUT}/feliu_wiener.csv
  "-DSTDERR_REGEX=Wiener-feedforward.*realisable reference within 0.8[0-9]* mrad")
flexlink_app_test(app.flexsim.feliu_wiener -DCMD=$<TARGET_FILE:flexsim>
  "-DARGS=${SCENARIOS}/feliu_wiener_1992.yaml|-o|${APP_OUT}/feliu_wiener_sim.csv" -DMUST_EXIST=${APP_OUT}/feliu_wiener_sim.csv
  "-DSTDERR_REGEX=Wiener-feedforward \\(motor angle, tracked by the PD\\).*Final theta1 = 0.2")
flexlink_app_test(app.flextraj.no_trajectory -DCMD=$<TARGET_FILE:flextraj>
  "-DARGS=${SCENARIOS}/default.yaml|-o|${APP_OUT}/none_traj.csv" -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON
  "-DSTDERR_REGEX=no trajectory section" -DMUST_NOT_EXIST=${APP_OUT}/none_traj.csv)

# flexrecord (issue #6): recordings made on the truth plant; help/version, a short recording with an effect,
# the header a user reads, and bad input (exit 2, one line naming what is valid, no file).
foreach(what help version)
  set(regex "usage:")
  if(what STREQUAL "version")
    set(regex "flexrecord \\(flexlink\\) ${PROJECT_VERSION}")
  endif()
  flexlink_app_test(app.flexrecord.${what} -DCMD=$<TARGET_FILE:flexrecord> -DARGS=--${what} "-DSTDOUT_REGEX=${regex}")
endforeach()
flexlink_app_test(app.flexrecord.deluca_panzer -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/deluca_panzer_2008.yaml|--duration|0.3|--effect|coulomb_friction:torque=0.02|--seed|3|-o|${APP_OUT}/dp_rec.csv"
  -DMUST_EXIST=${APP_OUT}/dp_rec.csv
  "-DSTDERR_REGEX=^Recorded 'deluca_panzer_2008' on the truth plant: 24 Hermite elements.*4\\.05[0-9]*, 12\\.3[0-9]*, 22\\.8[0-9]* Hz.*coulomb_friction \\(torque 0\\.02 N m, velocity 0\\.01 rad/s\\).*seed 3.*301 rows at 1000 Hz \\(t, tau1, hub_angle, strain_base, tip_acc\\)")
flexlink_app_test(app.flexrecord.header -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/default.yaml|--duration|0.02|--quiet|-o|-"
  "-DSTDOUT_REGEX=^t,tau1,hub_angle,strain_base,tip_acc\n0,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+\n")
flexlink_app_test(app.flexrecord.unknown_effect -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/default.yaml|--effect|friction:torque=1|-o|${APP_OUT}/bad_rec.csv" -DEXPECT_RC=2
  -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=unknown effect 'friction' \\(valid: coulomb_friction, viscous_friction, stiction"
  -DMUST_NOT_EXIST=${APP_OUT}/bad_rec.csv)
flexlink_app_test(app.flexrecord.unknown_parameter -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/default.yaml|--effect|coulomb_friction:force=1|-o|${APP_OUT}/bad_rec.csv" -DEXPECT_RC=2
  -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=unknown parameter 'force' \\(valid: torque, velocity\\)"
  -DMUST_NOT_EXIST=${APP_OUT}/bad_rec.csv)
flexlink_app_test(app.flexrecord.unknown_sensor -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/default.yaml|--effect|sensor_gain:sensor=nope,gain=1.1|-o|${APP_OUT}/bad_rec.csv" -DEXPECT_RC=2
  -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=no sensor 'nope' in the scenario \\(sensors: hub_angle, strain_base, tip_acc\\)"
  -DMUST_NOT_EXIST=${APP_OUT}/bad_rec.csv)
flexlink_app_test(app.flexrecord.three_links -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${CMAKE_CURRENT_SOURCE_DIR}/scenarios/three_links.yaml|-o|${APP_OUT}/bad_rec.csv" -DEXPECT_RC=2
  -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=one or two links \\(the scenario has 3 links\\)" -DMUST_NOT_EXIST=${APP_OUT}/bad_rec.csv)
# Two links: the two-link truth plant (0.1 s of data/scenarios/two_link_steel_strip.yaml), a column per joint.
flexlink_app_test(app.flexrecord.two_links -DCMD=$<TARGET_FILE:flexrecord>
  "-DARGS=${SCENARIOS}/two_link_steel_strip.yaml|--duration|0.1|--quiet|-o|-"
  "-DSTDOUT_REGEX=^t,tau1,tau2,shoulder,elbow,strain1,strain2,tip_acc\n0,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+,[-0-9.e]+,")
flexlink_app_test(app.flexrecord.bad_option -DCMD=$<TARGET_FILE:flexrecord> "-DARGS=${SCENARIOS}/default.yaml|--seed|-4"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=--seed: '-4' should be a non-negative integer")

# flexdiag (issue #6): help/version and bad input (exit 2, one line, no report directory).
flexlink_app_test(app.flexdiag.help -DCMD=$<TARGET_FILE:flexdiag> -DARGS=--help "-DSTDOUT_REGEX=usage: flexdiag --scenario")
flexlink_app_test(app.flexdiag.version -DCMD=$<TARGET_FILE:flexdiag> -DARGS=--version
  "-DSTDOUT_REGEX=flexdiag \\(flexlink\\) ${PROJECT_VERSION}")
flexlink_app_test(app.flexdiag.unknown_option -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_open.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--out|${APP_OUT}/diag_bad|--replay|sideways"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=--replay: 'sideways' is not one of auto, open_loop" -DMUST_NOT_EXIST=${APP_OUT}/diag_bad)
flexlink_app_test(app.flexdiag.missing_out -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_open.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=--scenario, --recording and --out are all required")
# A fractional or infinite thread count is refused (it was read as 2, or as an undefined conversion of inf).
foreach(bad 2.5 inf)
  flexlink_app_test(app.flexdiag.threads_${bad} -DCMD=$<TARGET_FILE:flexdiag>
    "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_open.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--out|${APP_OUT}/diag_threads|--threads|${bad}"
    -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=option --threads: expected an integer >= 1, got '${bad}'"
    -DMUST_NOT_EXIST=${APP_OUT}/diag_threads)
endforeach()
# flexid (issue #14 item 4): help/version and bad input (exit 2, one line, no output directory).
flexlink_app_test(app.flexid.help -DCMD=$<TARGET_FILE:flexid> -DARGS=--help "-DSTDOUT_REGEX=usage: flexid --recording")
flexlink_app_test(app.flexid.version -DCMD=$<TARGET_FILE:flexid> -DARGS=--version "-DSTDOUT_REGEX=flexid \\(flexlink\\) ${PROJECT_VERSION}")
flexlink_app_test(app.flexid.missing_out -DCMD=$<TARGET_FILE:flexid>
  "-DARGS=--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--input|tau1|--output|hub_angle"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=--recording, --input, --output and --out are all required")
flexlink_app_test(app.flexid.no_column -DCMD=$<TARGET_FILE:flexid>
  "-DARGS=--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--input|tau1|--output|nowhere|--out|${APP_OUT}/id_bad"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=open_clean.csv: no column 'nowhere'" -DMUST_NOT_EXIST=${APP_OUT}/id_bad)
flexlink_app_test(app.flexid.bad_band -DCMD=$<TARGET_FILE:flexid>
  "-DARGS=--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--input|tau1|--output|hub_angle|--out|${APP_OUT}/id_bad|--band|5,2"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=option --band: F_MAX must exceed F_MIN" -DMUST_NOT_EXIST=${APP_OUT}/id_bad)
# A recording with its input in it: the modes of the open-loop truth-plant run (strain gauge), the report written.
flexlink_app_test(app.flexid.open_recording -DCMD=$<TARGET_FILE:flexid>
  "-DARGS=--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_clean.csv|--input|tau1|--output|strain_base|--out|${APP_OUT}/id_open|--max-modes|4"
  "-DSTDOUT_REGEX=mode 1: [0-9.]+ Hz" -DMUST_EXIST=${APP_OUT}/id_open/identification.json)
# --input-column takes one column per joint, comma separated: an empty name, or a count that does not match a
# closed loop's joints, is refused.
flexlink_app_test(app.flexdiag.input_column_empty_name -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_closed.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/closed_clean.csv|--out|${APP_OUT}/diag_cols|--input-column|tau1,"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=option --input-column: empty item in 'tau1,'" -DMUST_NOT_EXIST=${APP_OUT}/diag_cols)
flexlink_app_test(app.flexdiag.input_column_count -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_closed.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/closed_clean.csv|--out|${APP_OUT}/diag_cols|--input-column|tau1,t"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=2 command columns for a controller of 1 joints" -DMUST_NOT_EXIST=${APP_OUT}/diag_cols)
flexlink_app_test(app.flexdiag.recording_missing_column -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_open.yaml|--recording|${PROJECT_SOURCE_DIR}/data/recordings/open_input.csv|--out|${APP_OUT}/diag_bad2"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=hub_angle" -DMUST_NOT_EXIST=${APP_OUT}/diag_bad2)
# Two rows left out of a recording (a gap in its times): the replays run on a uniform grid, so the diagnosis refuses
# it naming the row, instead of comparing every later sample with the wrong model value (issue #17 item 7).
flexlink_app_test(app.flexdiag.recording_gap -DCMD=$<TARGET_FILE:flexdiag>
  "-DARGS=--scenario|${PROJECT_SOURCE_DIR}/data/recordings/nominal_open.yaml|--recording|${PROJECT_SOURCE_DIR}/tests/recordings/open_clean_gap.csv|--out|${APP_OUT}/diag_gap"
  -DEXPECT_RC=2 -DSTDERR_ONE_LINE=ON "-DSTDERR_REGEX=open_clean_gap.csv: row 200, column 't': 0.4 s follows 0.394 s, a step of 0.006 s where the others are 0.002 s: the diagnosis needs uniform sampling"
  -DMUST_NOT_EXIST=${APP_OUT}/diag_gap)
