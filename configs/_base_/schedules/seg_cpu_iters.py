# CPU schedule shared by the *_sim_cpu segmenters: the models' own optimizers, a short warm-up
# and poly decay over `max_iters` (paper 80k / 160k), validation and a checkpoint every 400.
max_iters = 1200
warmup_iters = 100
train_cfg = dict(_delete_=True, type='IterBasedTrainLoop', max_iters=max_iters,
                 val_interval=400)
default_hooks = dict(
    logger=dict(type='LoggerHook', interval=20, log_metric_by_epoch=False),
    checkpoint=dict(type='CheckpointHook', by_epoch=False, interval=400, max_keep_ckpts=1,
                    save_last=True))
