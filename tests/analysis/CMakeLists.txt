# analysis: per-session gait metrics and the ANOVA across sessions, on a real
# short session that the test makes with `bws run --sim` (two_conditions.lua).
bws_add_test(test_analysis SOURCES test_session_analysis.cpp test_compare.cpp test_analyze_cli.cpp
             LIBS bws_analysis bws_core)
target_compile_definitions(test_analysis PRIVATE BWS_BINARY="$<TARGET_FILE:bws>")
add_dependencies(test_analysis bws)
