# planning tests: zones, exact integration and final approach; plans of the four
# move kinds checked densely against the limits; determinism; refusals; the
# BWS_LIFT_PLAN message and the control-rate sampler.
bws_add_test(test_planning
  SOURCES test_planning_parts.cpp test_lift_planner.cpp test_plan_output.cpp
  LIBS bws_planning bws_subject bws_core bws_msgs)
