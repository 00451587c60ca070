// Exact Fisher-vector products of a Gaussian policy, for CPO / TRPO.
//
// Policy π_φ(a|s) = N(μ_θ(s), diag σ²), σ = exp(log_std), φ = [θ; log_std]
// (θ the mean network's params(), then the d log-stds). For the batch of
// states of the last forward pass, with J_b = ∂μ_θ(s_b)/∂θ,
//   F = (1/B) Σ_b [ J_bᵀ diag(1/σ²) J_b      0   ]
//                 [        0               2·I  ]
// which is exactly the Hessian of the mean KL(π_old ‖ π_φ) at φ = φ_old
// (the "∇(∇KL·v)" of safety-starter-agents, without second derivatives).
// F v costs one JVP (MlpT::jvp, forward mode) and one backward pass:
//   u = J v_θ;  u ← diag(1/σ²) u / B;  (F v)_θ = Jᵀ u;  (F v)_logσ = 2 v_logσ.
#pragma once

#include "backend/nn/mlp.h"

namespace s2c::nn {

// out = F v + damping · v. ws must hold mean_net.forward(states, ws); v and
// out have mean_net.num_params() + log_std.size() entries (layout [θ; log_std]).
template <class T>
void gaussian_fisher_vector_product(const MlpT<T>& mean_net, typename MlpT<T>::Workspace& ws,
                                    const Eigen::Ref<const typename MlpT<T>::Vector>& log_std,
                                    const Eigen::Ref<const typename MlpT<T>::Vector>& v,
                                    Eigen::Ref<typename MlpT<T>::Vector> out, T damping = T(0));

}  // namespace s2c::nn
