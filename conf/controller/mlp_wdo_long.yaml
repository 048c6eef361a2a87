# The learned baseline with 8 x the fusion navigator's budget (128 x 20 evaluations instead of 16 x 20).
# Its rollouts are cheap: this tuning still takes less wall time than controller=fusion_wdo_tune's
# (142 s against 241 s on the 2-core VM; docs/baselines.md).
defaults:
  - mlp_wdo
  - _self_
name: mlp_wdo_long
label: MLP-WDO, 8x budget
max_iter: 127
