"""Loading the pipeline configuration from ROS 2 parameters YAML files."""

from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest
import yaml

from friction_sensing.config_loader import load_pipeline_config, pipeline_config_from_parameters
from friction_sensing.errors import ConfigError
from friction_sensing.pipeline_config import PipelineConfig

SHIPPED = Path(__file__).resolve().parents[1] / 'config' / 'friction.yaml'


def test_shipped_file_gives_the_documented_defaults():
    assert load_pipeline_config(SHIPPED) == PipelineConfig()


def test_every_shipped_tuning_value_has_a_comment_with_a_unit():
    values = 0
    for line in SHIPPED.read_text(encoding='utf-8').splitlines():
        content = line.split('#')[0].strip()
        if not content or content.endswith(':'):
            continue  # comment, blank line or section header
        values += 1
        assert '# [' in line, f'value without unit comment: {line.strip()}'
    assert values == count_leaf_fields(PipelineConfig())  # every parameter is listed


def count_leaf_fields(config):
    return sum(
        count_leaf_fields(getattr(config, f.name)) if is_dataclass(getattr(config, f.name)) else 1
        for f in fields(config)
    )


def test_node_sections_override_wildcard_and_accept_dotted_names():
    document = yaml.safe_load(
        """
        /**:
          ros__parameters:
            sample_rate_hz: 200.0
            use_sim_time: false
        /plow/filter_node:
          ros__parameters:
            filter_type: hann_mean
            hann_mean.window_s: 0.5
            friction: {normal_force_n: 1800}
        steering_compensation_node:
          ros__parameters: {enabled: false}
        change_detector_node:
          ros__parameters: {method: cusum, mu_on_below: 0.5}
        applicator_node:
          ros__parameters: {anything: 1}
        """
    )
    config = pipeline_config_from_parameters(document)
    assert config.sample_rate_hz == 200.0
    assert config.filter.filter_type == 'hann_mean'
    assert config.filter.hann_mean.window_s == 0.5
    assert config.friction.normal_force_n == 1800.0
    assert isinstance(config.friction.normal_force_n, float)
    assert config.steering.enabled is False
    assert config.detector.method == 'cusum'
    assert config.detector.mu_on_below == 0.5


@pytest.mark.parametrize(
    ('text', 'message'),
    [
        (
            'filter_node: {ros__parameters: {biased_qmf: {windw_s: 1.0}}}',
            'unknown parameter filter.biased_qmf.windw_s',
        ),
        ('filter_node: {ros__parameters: {filter_type: median}}', "unknown filter_type 'median'"),
        ('change_detector_node: {ros__parameters: {mu_on_below: 1.2}}', 'mu_on_below'),
        (
            'change_detector_node: {ros__parameters: {mu_threshold: 0.5}}',
            r'unknown parameter detector.mu_threshold \(now mu_on_below\)',
        ),
        ('filter_node: {ros__parameters: {hann_mean: {window_s: -1}}}', 'window_s must be > 0'),
        ('filter_node: {ros__parameters: {biased_qmf: {adapt_bias: 1}}}', 'adapt_bias'),
        (
            'filter_node: {ros__parameters: {friction: {normal_force_n: heavy}}}',
            'normal_force_n must be of type float',
        ),
        (
            'filter_node: {ros__parameters: {sample_rate_hz: 400.0}}\n'
            'change_detector_node: {ros__parameters: {sample_rate_hz: 200.0}}',
            'sample_rate_hz differs',
        ),
        ('filter_node: {params: {}}', "must contain 'ros__parameters'"),
        ('- just a list', 'must map node names'),
        ('filter_node: {ros__parameters: {accel_aided: {delays_samples: 3}}}', 'must be a list'),
    ],
)
def test_invalid_files_raise_config_error(tmp_path, text, message):
    path = tmp_path / 'params.yaml'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(ConfigError, match=message):
        load_pipeline_config(path)


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match='cannot read parameters file'):
        load_pipeline_config(tmp_path / 'missing.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('filter_node: {ros__parameters: [', encoding='utf-8')
    with pytest.raises(ConfigError, match='not valid YAML'):
        load_pipeline_config(bad)


def test_ignored_names_are_skipped(tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text('filter_node: {ros__parameters: {input_topic: /x}}', encoding='utf-8')
    with pytest.raises(ConfigError, match='unknown parameter'):
        load_pipeline_config(path)
    assert load_pipeline_config(path, ignored={'input_topic'}) == PipelineConfig()
