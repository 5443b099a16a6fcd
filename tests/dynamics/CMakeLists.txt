# Transition learning (chapter 5, section 7.3): transition features, the exact and Bernstein
# solvers, error models with the full T, and the DBN_EM baseline.
irl_add_test(NAME dynamics_test
  SOURCES feature_solvers_test.cpp transition_model_test.cpp dbn_em_test.cpp
  LIBS irl_core irl_domains)
