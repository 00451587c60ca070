#include "backend/nn/fisher.h"

#include <stdexcept>

namespace s2c::nn {

template <class T>
void gaussian_fisher_vector_product(const MlpT<T>& mean_net, typename MlpT<T>::Workspace& ws,
                                    const Eigen::Ref<const typename MlpT<T>::Vector>& log_std,
                                    const Eigen::Ref<const typename MlpT<T>::Vector>& v,
                                    Eigen::Ref<typename MlpT<T>::Vector> out, T damping) {
  const Eigen::Index n = mean_net.num_params(), d = log_std.size();
  if (d != mean_net.outputs() || v.size() != n + d || out.size() != n + d)
    throw std::invalid_argument("s2c::nn::gaussian_fisher_vector_product: sizes of log_std, v or out");
  const Eigen::Index B = ws.batch();
  if (B <= 0) throw std::invalid_argument("s2c::nn::gaussian_fisher_vector_product: no forward pass in ws");
  const typename MlpT<T>::Vector scale = ((T(-2) * log_std.array()).exp() / T(B)).matrix();
  typename MlpT<T>::Matrix u = mean_net.jvp(ws, v.head(n));
  u.array().colwise() *= scale.array();
  out.head(n).setZero();
  mean_net.backward_into(ws, u, out.data(), nullptr);
  out.tail(d) = T(2) * v.tail(d);
  if (damping != T(0)) out += damping * v;
}

template void gaussian_fisher_vector_product<float>(const MlpT<float>&, MlpT<float>::Workspace&,
                                                    const Eigen::Ref<const MlpT<float>::Vector>&,
                                                    const Eigen::Ref<const MlpT<float>::Vector>&,
                                                    Eigen::Ref<MlpT<float>::Vector>, float);
template void gaussian_fisher_vector_product<double>(const MlpT<double>&, MlpT<double>::Workspace&,
                                                     const Eigen::Ref<const MlpT<double>::Vector>&,
                                                     const Eigen::Ref<const MlpT<double>::Vector>&,
                                                     Eigen::Ref<MlpT<double>::Vector>, double);

}  // namespace s2c::nn
