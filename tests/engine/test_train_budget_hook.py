"""TrainBudgetHook on toy runners with a mocked clock: the hard stop, the fitted schedule, refits
inside a running one-cycle phase (the recipe's four schedulers, validations in between) and
resuming."""
import copy

from collections import Counter

import pytest
import torch
from mmengine.config import Config
from mmengine.evaluator import BaseMetric
from mmengine.hooks import Hook
from mmengine.registry import METRICS

import rzdg.openmmlab  # noqa: F401  (registers TrainBudgetHook)
import rzdg.engine.train_budget_hook as budget_mod

RECIPE = 'configs/pointpillars_rzdg_sim_cpu.py'


@METRICS.register_module(force=True)
class _ToyLossMetric(BaseMetric):
    """A validation for the toy runner: the mean prediction, so val loops really run."""

    def process(self, data_batch, data_samples):
        self.results.extend(float(s) for s in data_samples)

    def compute_metrics(self, results):
        return {'toy': sum(results) / max(len(results), 1)}


def _toy_runner(tmp_path, hooks, max_iters=50, param_scheduler=None, optimizer=None,
                val_interval=None, resume_from=None, name=None):
    from mmengine.model import BaseModel
    from mmengine.runner import Runner

    class Toy(BaseModel):
        def __init__(self):
            super().__init__()
            self.w = torch.nn.Parameter(torch.zeros(1))

        def forward(self, inputs, data_samples=None, mode='loss'):
            if mode == 'loss':
                return {"loss": ((self.w - inputs.float()) ** 2).mean()}
            return [self.w.detach().clone() for _ in range(len(inputs))]

    loader = dict(dataset=[dict(inputs=torch.ones(1))] * 400, batch_size=2,
                  sampler=dict(type='DefaultSampler', shuffle=False),
                  collate_fn=dict(type='default_collate'))
    val = {}
    if val_interval:
        val = dict(val_dataloader=dict(loader, dataset=[dict(inputs=torch.ones(1))] * 2),
                   val_cfg=dict(type='ValLoop'), val_evaluator=dict(type='_ToyLossMetric'))
    # the detectors' scope: a Runner leaves its scope current for registry builds after it
    # its own experiment name: runners built within one second otherwise share a MessageHub
    return Runner(model=Toy(), work_dir=str(tmp_path), default_scope='mmdet3d',
                  experiment_name=name or f'toy_{tmp_path.name}',
                  # one epoch longer than the run: mmengine's loop sleeps 2 s at each epoch end
                  train_dataloader=loader,
                  optim_wrapper=dict(optimizer=optimizer or dict(type='SGD', lr=0.1)),
                  train_cfg=dict(type='IterBasedTrainLoop', max_iters=max_iters,
                                 val_interval=val_interval or max_iters + 1),
                  custom_hooks=hooks, param_scheduler=param_scheduler, **val,
                  load_from=resume_from, resume=resume_from is not None,
                  default_hooks=dict(checkpoint=dict(type='CheckpointHook', interval=10,
                                                     by_epoch=False, save_last=True)))


def _clock(monkeypatch, steps):
    """time.monotonic for the hook: each call advances by the next of ``steps`` seconds."""
    now = [0.0]
    it = iter(steps)

    def tick():
        now[0] += next(it)
        return now[0]
    monkeypatch.setattr(budget_mod.time, 'monotonic', tick)


def _recipe_one_cycle(iters: int):
    """The CPU recipe's four schedulers (one-cycle lr and AdamW beta1) rescaled to ``iters``."""
    cfg = Config.fromfile(RECIPE)
    scale = iters / cfg.train_cfg.max_iters
    out = []
    for s in copy.deepcopy(cfg.param_scheduler):
        s = dict(s)
        for key in ('begin', 'end', 'T_max'):
            s[key] = round(s[key] * scale)
        out.append(s)
    return out, cfg.lr


def test_train_budget_hook_ends_training_and_saves_the_last_iteration(tmp_path, monkeypatch):
    _clock(monkeypatch, [30] * 10_000)       # every call: 30 s later
    runner = _toy_runner(tmp_path, [dict(type='TrainBudgetHook', minutes=2.0)])
    runner.train()
    # before_train at t=30, then one check per iteration: 60, 90, 120, 150 s -> iteration 4 last
    assert runner.iter == 4
    assert (tmp_path / 'iter_4.pth').is_file()
    assert runner.message_hub.get_info('train_budget_stopped_at') == 4


def test_train_budget_hook_fits_the_schedule_to_the_budget(tmp_path, monkeypatch):
    """A 50-iteration cosine schedule at 30 s/iter in a 10-min budget: the hook shrinks loop and
    scheduler alike, so training ends by itself with the learning rate at its minimum."""
    _clock(monkeypatch, [30] * 10_000)
    cosine = dict(type='CosineAnnealingLR', T_max=50, begin=0, end=50, eta_min=1e-4,
                  by_epoch=False)
    runner = _toy_runner(tmp_path, [dict(type='TrainBudgetHook', minutes=10.0, fit_schedule=True,
                                         calibrate_iters=3)], param_scheduler=[cosine])
    runner.train()
    fitted = runner.message_hub.get_info('train_budget_fitted_iters')
    assert 15 <= fitted <= 20, fitted
    assert runner.iter == fitted                       # ended by the schedule, not the hard stop
    assert runner.message_hub.get_info('train_budget_stopped_at') is None
    scheduler = runner.param_schedulers[0]
    assert (scheduler.end, scheduler.T_max) == (fitted, fitted - 1)
    assert runner.optim_wrapper.get_lr()['lr'][0] == pytest.approx(1e-4)   # cosine completed


def test_refits_inside_a_running_one_cycle_phase_still_end_annealed(tmp_path, monkeypatch):
    """The recipe's one-cycle (lr up to 10x then down to 1e-4x, beta1 0.95 -> 0.85 -> 0.95) on
    100 iterations with a validation every 10; the machine slows down after 40 iterations, so
    the refits after the validations shrink the second phase while it runs. Every phase must
    still end at its eta_min, and training must end by its schedule."""
    schedulers, lr = _recipe_one_cycle(100)
    # 20 s per call at first (before_train_iter once per iteration, a validation = 2 calls),
    # then 45 s: the first fit keeps most of the schedule, later ones shrink a running phase
    _clock(monkeypatch, [20] * 45 + [45] * 10_000)
    runner = _toy_runner(tmp_path, [dict(type='TrainBudgetHook', minutes=30.0, fit_schedule=True,
                                         calibrate_iters=3)], max_iters=100,
                         param_scheduler=schedulers, val_interval=10,
                         optimizer=dict(type='AdamW', lr=lr, betas=(0.95, 0.99)))
    runner.train()
    hub = runner.message_hub
    fitted = hub.get_info('train_budget_fitted_iters')
    assert fitted < 100 and runner.iter == fitted
    assert hub.get_info('train_budget_stopped_at') is None
    lr_phase1, lr_phase2, mom_phase1, mom_phase2 = runner.param_schedulers
    # contiguous phases that end where the loop ends, each cosine reaching eta_min at its last
    # step
    assert lr_phase1.end == lr_phase2.begin and mom_phase1.end == mom_phase2.begin
    assert lr_phase2.end == mom_phase2.end == fitted
    for s in runner.param_schedulers:
        assert s.T_max == s.end - 1 - s.begin
    assert lr_phase2.begin < 40      # the second phase was running when it was shrunk
    final_lr = runner.optim_wrapper.get_lr()['lr'][0]
    final_beta1 = runner.optim_wrapper.optimizer.param_groups[0]['betas'][0]
    assert final_lr == pytest.approx(lr * 1e-4, rel=1e-6)
    assert final_beta1 == pytest.approx(0.95, rel=1e-9)


def test_shrink_maps_only_the_schedule_ahead():
    class Phase:
        def __init__(self, begin, end):
            self.begin, self.end, self.T_max = begin, end, end - begin

    done_phase, running, ahead = Phase(0, 20), Phase(20, 60), Phase(60, 100)
    budget_mod.shrink_schedulers([done_phase, running, ahead], done=40, planned=100, new_max=70)
    assert (done_phase.begin, done_phase.end, done_phase.T_max) == (0, 20, 20)
    # 40..100 -> 40..70: 60 -> 50, 100 -> 70
    assert (running.begin, running.end, running.T_max) == (20, 50, 29)
    assert (ahead.begin, ahead.end, ahead.T_max) == (50, 70, 19)


def test_shrink_moves_multistep_milestones():
    """A MultiStepLR's milestones (counted from its begin) move with the schedule: the decay
    at 1000 of 1200 iterations happens at 5/6 of a run shrunk to 600 too."""
    class MultiStep:
        def __init__(self):
            self.begin, self.end, self.milestones = 0, 1200, Counter({1000: 1})

    phase = MultiStep()
    budget_mod.shrink_schedulers([phase], done=100, planned=1200, new_max=650)
    # 100..1200 -> 100..650: 1000 -> 100 + 900 / 2 = 550
    assert (phase.begin, phase.end) == (0, 650)
    assert dict(phase.milestones) == {550: 1}


def test_a_resumed_run_keeps_its_budget_and_refits(tmp_path, monkeypatch):
    """Interrupted after its iteration-20 checkpoint, a fitted run resumes with its fitted
    length and the minutes it had used, and refits from its own timing."""
    cosine = dict(type='CosineAnnealingLR', T_max=100, begin=0, end=100, eta_min=1e-4,
                  by_epoch=False)
    hook = dict(type='TrainBudgetHook', minutes=30.0, fit_schedule=True, calibrate_iters=3)
    _clock(monkeypatch, [20] * 22 + [1e6])   # the process "dies": the budget runs out
    first = _toy_runner(tmp_path, [hook], max_iters=100, param_scheduler=[dict(cosine)],
                        name='toy_resume_a')
    first.train()
    fitted = first.message_hub.get_info('train_budget_fitted_iters')
    assert fitted < 100 and (tmp_path / 'iter_20.pth').is_file()

    _clock(monkeypatch, [30] * 10_000)       # a slower machine after the resume
    second = _toy_runner(tmp_path, [hook], max_iters=100, param_scheduler=[dict(cosine)],
                         resume_from=str(tmp_path / 'iter_20.pth'), name='toy_resume_b')
    budget = next(h for h in second.hooks if isinstance(h, budget_mod.TrainBudgetHook))
    second.train()
    assert budget._prior_s == pytest.approx(20 * 20, abs=40)   # carried over, not reset
    refitted = second.message_hub.get_info('train_budget_fitted_iters')
    assert refitted < fitted and second.iter == refitted
    assert second.message_hub.get_info('train_budget_stopped_at') is None
    assert second.optim_wrapper.get_lr()['lr'][0] == pytest.approx(1e-4)


def test_train_budget_hook_rejects_a_non_positive_budget():
    with pytest.raises(ValueError, match='minutes'):
        budget_mod.TrainBudgetHook(0)


class _Recorder(Hook):
    """Records, per training iteration, the learning rate it used and the fitted schedule
    length in the message hub (NORMAL priority: before ParamSchedulerHook steps the rate)."""

    priority = 'NORMAL'

    def __init__(self):
        self.lrs, self.fits = [], []

    def after_train_iter(self, runner, batch_idx, data_batch=None, outputs=None):
        self.lrs.append(runner.optim_wrapper.get_lr()['lr'][0])
        self.fits.append(runner.message_hub.get_info(budget_mod.TrainBudgetHook.FITTED_KEY))


def test_refits_of_linear_warmup_and_poly_end_where_they_should(tmp_path, monkeypatch):
    """The segmentation recipes' LinearLR warm-up + PolyLR, shrunk while the warm-up runs: the
    warm-up still reaches the base rate at its (moved) last iteration and the poly decay reaches
    eta_min at the run's last iteration (mmengine fixes both ``total_iters`` at construction)."""
    lr = 0.1
    schedulers = [dict(type='LinearLR', start_factor=1e-3, by_epoch=False, begin=0, end=20),
                  dict(type='PolyLR', eta_min=0.0, power=0.9, by_epoch=False, begin=20,
                       end=100)]
    _clock(monkeypatch, [20] * 10_000)
    record = _Recorder()
    runner = _toy_runner(tmp_path, [dict(type='TrainBudgetHook', minutes=20.0, fit_schedule=True,
                                         calibrate_iters=3), record], max_iters=100,
                         param_scheduler=schedulers, val_interval=10,
                         optimizer=dict(type='SGD', lr=lr))
    runner.train()
    warmup, poly = runner.param_schedulers
    fitted = runner.message_hub.get_info('train_budget_fitted_iters')
    assert 40 <= fitted < 70 and runner.iter == fitted == poly.end
    assert 4 < warmup.end < 20 and warmup.end == poly.begin     # shrunk while running
    assert record.lrs[warmup.end - 1] == pytest.approx(lr, rel=1e-6)
    warm = record.lrs[:warmup.end]
    assert all(b > a for a, b in zip(warm, warm[1:]))           # still rising throughout
    assert record.lrs[-1] == pytest.approx(0.0, abs=1e-12)
    assert max(record.lrs[warmup.end:]) == pytest.approx(lr, rel=1e-6)


def test_a_slow_spell_shrinks_only_while_it_lasts(tmp_path, monkeypatch):
    """Another job slows the first iterations 4.5x; the refits after it, timed on the fast
    iterations since the previous fit, lengthen the schedule back (never beyond the recipe's),
    and every phase still ends annealed."""
    schedulers, lr = _recipe_one_cycle(100)
    _clock(monkeypatch, [45] * 12 + [10] * 10_000)
    record = _Recorder()
    runner = _toy_runner(tmp_path, [dict(type='TrainBudgetHook', minutes=25.0, fit_schedule=True,
                                         calibrate_iters=3), record], max_iters=100,
                         param_scheduler=schedulers, val_interval=10,
                         optimizer=dict(type='AdamW', lr=lr, betas=(0.95, 0.99)))
    runner.train()
    fits = [f for f in record.fits if f is not None]
    first, final = fits[0], fits[-1]
    assert first < 60 and final > first + 20 and final <= 100, (first, final)
    assert runner.iter == final
    assert runner.message_hub.get_info('train_budget_stopped_at') is None
    for s in runner.param_schedulers:
        assert s.T_max == s.end - 1 - s.begin and s.end <= final
    assert record.lrs[-1] == pytest.approx(lr * 1e-4, rel=1e-6)
    assert runner.optim_wrapper.optimizer.param_groups[0]['betas'][0] == pytest.approx(0.95)
