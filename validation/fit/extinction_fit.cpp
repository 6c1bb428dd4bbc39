/*
 * extinction_fit.cpp - the Ceres side of extinction_fit.h: one residual
 * block per observation, analytic derivatives, Levenberg-Marquardt, then
 * ceres::Covariance for the standard errors and the Jacobian (through
 * Problem::Evaluate) for the first-order error bounds.
 */
#include "extinction_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>     // the solution operator (J^T J)^-1 J^T
#include <ceres/ceres.h>   // Problem, Solver, Covariance

namespace {

// r = A exp(-tau(x)) - y, with theta (degree values) and A as two blocks.
class ExtinctionResidual : public ceres::CostFunction {
public:
    ExtinctionResidual(double x, double y, int degree) : x_(x), y_(y), degree_(degree)
    {
        set_num_residuals(1);
        mutable_parameter_block_sizes()->push_back(degree);
        mutable_parameter_block_sizes()->push_back(1);
    }

    bool Evaluate(double const *const *parameters, double *residuals, double **jacobians) const override
    {
        const double *theta = parameters[0];
        const double A = parameters[1][0];
        double tau = 0.0, power = x_;
        double dtau[FIT_MAX_DEGREE];
        for (int k = 0; k < degree_; ++k) {
            dtau[k] = power / (k + 1);
            tau += theta[k] * dtau[k];
            power *= x_;
        }
        const double e = std::exp(-tau);
        residuals[0] = A * e - y_;
        if (jacobians) {
            if (jacobians[0])
                for (int k = 0; k < degree_; ++k) jacobians[0][k] = -A * e * dtau[k];
            if (jacobians[1]) jacobians[1][0] = e;
        }
        return std::isfinite(residuals[0]);
    }

private:
    double x_, y_;
    int degree_;
};

int fail(fit_result *r, const char *what)
{
    std::snprintf(r->message, sizeof r->message, "%s", what);
    return -1;
}

// A starting theta_0 for a homogeneous fit: the median of -log(y / A) / x.
double initial_sigma(const fit_problem *p)
{
    std::vector<double> s;
    for (size_t i = 0; i < p->n; ++i)
        if (p->x[i] > 0.0 && p->y[i] > 0.0 && p->scale > 0.0) s.push_back(-std::log(p->y[i] / p->scale) / p->x[i]);
    if (s.empty()) return 1.0;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    const double m = s[s.size() / 2];
    return std::isfinite(m) && m > 0.0 ? m : 1.0;
}

} // namespace

extern "C" int fit_extinction(const fit_problem *p, fit_result *r, double *residuals)
{
    *r = fit_result();
    if (!p || p->degree < 1 || p->degree > FIT_MAX_DEGREE) return fail(r, "degree must be 1 .. FIT_MAX_DEGREE");
    const int np = p->degree + (p->fit_scale ? 1 : 0);
    r->params = np;
    if (p->n <= static_cast<size_t>(np)) return fail(r, "fewer observations than parameters + 1");
    for (size_t i = 0; i < p->n; ++i)
        if (!std::isfinite(p->x[i]) || !std::isfinite(p->y[i])) return fail(r, "non-finite observation");

    double theta[FIT_MAX_DEGREE] = {0.0, 0.0, 0.0};
    if (p->initial)
        for (int k = 0; k < p->degree; ++k) theta[k] = p->initial[k];
    else
        theta[0] = initial_sigma(p);
    double A = p->scale;

    ceres::Problem problem;
    std::vector<ceres::ResidualBlockId> ids;
    ids.reserve(p->n);
    for (size_t i = 0; i < p->n; ++i)
        ids.push_back(problem.AddResidualBlock(new ExtinctionResidual(p->x[i], p->y[i], p->degree), nullptr, theta, &A));
    if (!p->fit_scale) problem.SetParameterBlockConstant(&A);

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 500;
    options.function_tolerance = 1e-16;
    options.parameter_tolerance = 1e-15;
    options.gradient_tolerance = 1e-20;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    std::snprintf(r->message, sizeof r->message, "%s", summary.BriefReport().c_str());
    r->iterations = static_cast<int>(summary.iterations.size());
    r->converged = summary.termination_type == ceres::CONVERGENCE;
    if (!summary.IsSolutionUsable()) return -1;

    // Residuals and the Jacobian at the solution, in parameter order theta, A.
    std::vector<double *> blocks{theta};
    if (p->fit_scale) blocks.push_back(&A);
    ceres::Problem::EvaluateOptions eval;
    eval.parameter_blocks = blocks;
    eval.residual_blocks = ids;
    double cost = 0.0;
    std::vector<double> res;
    ceres::CRSMatrix crs;
    problem.Evaluate(eval, &cost, &res, nullptr, &crs);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row)
        for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) J(row, crs.cols[k]) = crs.values[k];

    r->rss = 0.0;
    for (size_t i = 0; i < p->n; ++i) {
        r->rss += res[i] * res[i];
        r->max_abs_residual = std::max(r->max_abs_residual, std::fabs(res[i]));
        if (residuals) residuals[i] = res[i];
    }
    for (int k = 0; k < p->degree; ++k) r->estimate[k] = theta[k];
    if (p->fit_scale) r->estimate[p->degree] = A;

    // (J^T J)^-1 from Ceres, scaled by the residual variance.
    ceres::Covariance::Options copt;
    copt.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance covariance(copt);
    std::vector<std::pair<const double *, const double *>> pairs{{theta, theta}};
    if (p->fit_scale) {
        pairs.push_back({theta, &A});
        pairs.push_back({&A, &A});
    }
    if (!covariance.Compute(pairs, &problem)) return fail(r, "the covariance is singular (data do not constrain every parameter)");
    std::vector<const double *> cov_blocks(blocks.begin(), blocks.end());
    std::vector<double> C(static_cast<size_t>(np) * np);
    covariance.GetCovarianceMatrix(cov_blocks, C.data());
    const double s2 = r->rss / static_cast<double>(p->n - np);
    for (int a = 0; a < np; ++a) {
        for (int b = 0; b < np; ++b) r->covariance[a * FIT_MAX_PARAMS + b] = C[a * np + b] * s2;
        r->std_error[a] = std::sqrt(std::max(0.0, C[a * np + a] * s2));
    }

    // The solution operator P = (J^T J)^-1 J^T gives both the sandwich
    // covariance P diag(r^2) P^T and the first-order error bounds.
    const Eigen::MatrixXd P = (J.transpose() * J).ldlt().solve(J.transpose()); // np x n
    for (int a = 0; a < np; ++a) {
        double v = 0.0;
        for (size_t i = 0; i < p->n; ++i) {
            const double w = P(a, static_cast<Eigen::Index>(i)) * res[i];
            v += w * w;
        }
        r->robust_std_error[a] = std::sqrt(v);
    }
    if (p->error_bound) {
        for (int a = 0; a < np; ++a) {
            double b = 0.0;
            for (size_t i = 0; i < p->n; ++i) b += std::fabs(P(a, static_cast<Eigen::Index>(i))) * p->error_bound[i];
            r->error_bound[a] = b;
        }
    }
    return 0;
}
