# Vision, hearing and touch at once (footnote 1 of Section 3.3; stage=pretrain_joint): each
# batch holds one batch of each modality's walks.
name: joint
modalities: [vision, hearing, touch]
# as each modality's own file sets it (conf/modality/<m>.yaml says why)
encode_all: {vision: false, hearing: true, touch: true}
datamodule:
  _target_: cogmap.data.JointDataModule
  _recursive_: false   # JointDataModule builds each part with the shared room, cache and seed
  parts:
    vision: {_target_: cogmap.data.VisionDataModule, n_train: "${schedule.${stage.schedule_key}.n_train}", n_val: "${data.n_val}"}
    hearing: {_target_: cogmap.data.HearingDataModule, n_train: "${schedule.${stage.schedule_key}.n_train}", n_val: "${data.n_val}"}
    touch: {_target_: cogmap.data.TouchDataModule, n_train: "${schedule.${stage.schedule_key}.n_train}", n_val: "${data.n_val}"}
