"""The train command line: defaults < YAML < flags, clear errors, the shipped recipe."""
from dataclasses import fields

import pytest
from bag_helpers import REPO

from ngc_ros.cli.train import build_parser, main, make_recipe, resolve
from ngc_ros.model.config import NGCConfig
from ngc_ros.training.recipe import RECIPE_FIELDS


def settings_for(argv):
    return resolve(build_parser().parse_args(argv))


def test_flags_override_the_yaml_file_which_overrides_defaults(tmp_path):
    config = tmp_path / 'c.yaml'
    config.write_text('data: cmu-clips\ndata_dir: /x\nout: /y\nepochs: 7\nloss_lambda: 0.9\n')
    settings = settings_for(['--config', str(config), '--loss-lambda', '0.2'])
    assert settings['epochs'] == 7 and settings['loss_lambda'] == 0.2
    assert settings['seed'] == 0 and settings['data_dir'] == '/x'


def test_every_network_and_recipe_setting_is_a_flag():
    flags = build_parser().format_help()
    names = [f.name for f in fields(NGCConfig)
             if f.name not in ('edges', 'num_joints', 'num_classes')] + list(RECIPE_FIELDS)
    for name in names:
        assert f'--{name.replace("_", "-")} ' in flags
    settings = settings_for(['--data', 'h36m', '--data-dir', 'd', '--out', 'o',
                             '--qk-gcn-dims', '5,2', '--unit-penalty', 'false'])
    assert settings['qk_gcn_dims'] == (5, 2) and settings['unit_penalty'] is False


def test_the_default_recipe_names_only_known_settings_and_valid_values():
    settings = settings_for(['--config', str(REPO / 'params' / 'train_default.yaml'),
                             '--data-dir', 'd'])
    hyper = {k: v for k, v in settings.items() if k in NGCConfig.__dataclass_fields__}
    hyper['displacement_scale'] = hyper['displacement_scale'] or 1.0
    assert NGCConfig(**hyper).baseline_gate
    recipe = make_recipe(settings)
    assert recipe.loss.loss_lambda == 0.4 and not recipe.loss.unit_penalty
    assert recipe.epochs == settings['epochs'] and recipe.teacher_forcing_start == 0.0


@pytest.mark.parametrize('argv,message', [
    (['--data', 'cmu-clips', '--out', 'o'], '--data-dir is required'),
    (['--data', 'ntu', '--data-dir', '/nonexistent', '--out', 'o'],
     'no NTU *.skeleton files here or in /nonexistent/nturgb+d_skeletons'),
])
def test_bad_invocations_exit_2_with_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and 'Traceback' not in err


def test_unknown_yaml_keys_are_refused(tmp_path, capsys):
    config = tmp_path / 'c.yaml'
    config.write_text('data: cmu-clips\nlearnig_rate: 0.1\n')
    assert main(['--config', str(config)]) == 2
    assert "unknown settings ['learnig_rate']" in capsys.readouterr().err




def test_the_epoch_criterion_defaults_to_the_error_and_a_bad_one_is_one_line(tmp_path, capsys):
    base = ['--data', 'cmu-clips', '--data-dir', 'd', '--out', 'o']
    assert settings_for(base)['select_by'] == 'val_error'
    assert settings_for(base)['keep_epochs'] is False
    chosen = settings_for([*base, '--select-by', 'val_total', '--keep-epochs'])
    assert chosen['select_by'] == 'val_total' and chosen['keep_epochs'] is True
    near = [*base, '--select-by', 'val_error_near_best_accuracy']
    assert settings_for([*near, '--keep-epochs'])['select_by'] == near[-1]
    assert main(near) == 2      # refused before any data is read: best.pt copies kept epochs
    assert 'val_error_near_best_accuracy needs keep_epochs' in capsys.readouterr().err
    config = tmp_path / 'c.yaml'
    config.write_text('data: cmu-clips\ndata_dir: d\nout: o\nselect_by: val_accuracy\n')
    assert main(['--config', str(config)]) == 2
    assert 'select_by must be one of val_error, val_total' in capsys.readouterr().err
