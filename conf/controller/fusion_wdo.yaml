# The fusion navigator with the tuned values shipped in presets/fusion_wdo.yaml (its first lines name the
# command that made them: controller=fusion_wdo_tune at the default budget).  Drives at once, tunes nothing.
defaults:
  - /schema/controller@_here_: FusionController
  - _self_
name: fusion_wdo
label: Fusion-WDO
colour: purple
params: shipped
shipped: fusion_wdo.yaml
