// backend/nn in one include: networks, losses, optimizers, distributions,
// Fisher products, normalizer, checkpoints, thread setting.
#pragma once

#include "backend/nn/activation.h"
#include "backend/nn/checkpoint.h"
#include "backend/nn/distributions.h"
#include "backend/nn/fisher.h"
#include "backend/nn/loss.h"
#include "backend/nn/mlp.h"
#include "backend/nn/normalizer.h"
#include "backend/nn/optim.h"
#include "backend/nn/parallel.h"
