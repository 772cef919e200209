// imupose/learn: the learning side: SE kernel, GP model and its training, CG optimiser, SMO SVM and its
// training and cross-validation, activity window, HMM filter, estimator, baselines.
#pragma once

#include "imupose/learn/activity_window.hpp"
#include "imupose/learn/baselines.hpp"
#include "imupose/learn/bfgs_minimizer.hpp"
#include "imupose/learn/cg_minimizer.hpp"
#include "imupose/learn/estimator.hpp"
#include "imupose/learn/gp_likelihood.hpp"
#include "imupose/learn/gp_model.hpp"
#include "imupose/learn/gp_objective.hpp"
#include "imupose/learn/gp_training.hpp"
#include "imupose/learn/gp_warm_start.hpp"
#include "imupose/learn/hmm_filter.hpp"
#include "imupose/learn/se_kernel.hpp"
#include "imupose/learn/smo_solver.hpp"
#include "imupose/learn/svm_cross_validation.hpp"
#include "imupose/learn/svm_model.hpp"
#include "imupose/learn/svm_training.hpp"
