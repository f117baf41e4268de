// Latent-mode pruning: which latent values get decoded.
//
// Of Trajectron++'s 25 latent values only a few carry probability for a given input
// (evidential sparsification, Itkina et al. 2020). Keeping the smallest set whose
// p(z|x) mass reaches 1 - eps, or the top k, and decoding only those saves decoder
// time in proportion; the argmax z is always kept, so the most-likely path is exactly
// the unpruned one.
#pragma once

namespace trajrt::detail {

// Marks kept[k] (0/1) for the most probable values until their mass reaches
// 1 - mass_eps (mass_eps <= 0: no mass criterion) and at most topk of them (topk <= 0:
// no count criterion); ties keep the lower index first. Returns how many are kept.
// `order` is scratch for K ints. No allocation.
int select_modes(const float* pz, int K, double mass_eps, int topk, unsigned char* kept, int* order);

}  // namespace trajrt::detail
