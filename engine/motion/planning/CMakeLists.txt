# planning: OMPL-planned lift moves (parked -> tracking, phase -> phase, back to
# rest, recovery after a hold) in (t, z, ż, z̈) with jerk as the control.
add_library(bws_planning
  pelvis_path.cpp
  lift_zones.cpp
  lift_plan.cpp
  final_approach.cpp
  ompl_lift_model.cpp
  lift_planner.cpp
  plan_sampler.cpp
  plan_message.cpp
  pelvis_estimate.cpp
  escape_path.cpp)
target_include_directories(bws_planning PUBLIC ${PROJECT_SOURCE_DIR}/engine)
target_link_libraries(bws_planning PUBLIC bws_core bws_msgs PRIVATE bws_ompl)
