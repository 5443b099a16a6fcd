# The evaluation domains of chapter 4: the fugitive reconnaissance grid and the ball-sorting task.
irl_add_test(NAME domains_test SOURCES fugitive_test.cpp ball_sorting_test.cpp patrol_test.cpp patrol_task_test.cpp LIBS irl_core irl_domains)
