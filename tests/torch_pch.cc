// Only here to build the precompiled <torch/torch.h> the libtorch tests share.
