//! Query pools: GPU timestamps (how long each pass of a frame took on the GPU) and
//! pipeline statistics (how many times each shader stage ran), read back after the
//! submission that wrote them has completed.

use std::sync::Arc;

use ash::vk;

use super::VkResultExt;
use super::context::Context;
use super::error::{Error, Result};

/// A `VkQueryPool`, destroyed on drop.
pub struct QueryPool {
    pool: vk::QueryPool,
    count: u32,
    /// Values each query writes: 1 for a timestamp, one per counter for statistics.
    values_per_query: usize,
    ctx: Arc<Context>,
}

/// The pipeline statistics a frame counts, in the order Vulkan writes them (by bit).
pub const PIPELINE_STATISTICS: vk::QueryPipelineStatisticFlags =
    vk::QueryPipelineStatisticFlags::from_raw(
        vk::QueryPipelineStatisticFlags::INPUT_ASSEMBLY_PRIMITIVES.as_raw()
            | vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS.as_raw()
            | vk::QueryPipelineStatisticFlags::CLIPPING_INVOCATIONS.as_raw()
            | vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES.as_raw()
            | vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS.as_raw(),
    );

/// How many counters [`PIPELINE_STATISTICS`] has.
pub const PIPELINE_STATISTICS_COUNT: usize = PIPELINE_STATISTICS.as_raw().count_ones() as usize;

impl QueryPool {
    /// `count` timestamp queries. The device's graphics queue must have timestamps
    /// (`timestampValidBits` > 0).
    pub fn timestamps(ctx: &Arc<Context>, count: u32) -> Result<Self> {
        if ctx.adapter().limits.timestamp_valid_bits == 0 {
            return Err(Error::Unsupported(
                "timestamps on the graphics queue".into(),
            ));
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(count);
        Self::new(ctx, &info, count, 1)
    }

    /// `count` queries counting [`PIPELINE_STATISTICS`]; the device must have the
    /// `pipelineStatisticsQuery` feature (enabled by the context where it exists).
    pub fn pipeline_statistics(ctx: &Arc<Context>, count: u32) -> Result<Self> {
        if !ctx.adapter().features.pipeline_statistics_query {
            return Err(Error::Unsupported("pipelineStatisticsQuery".into()));
        }
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::PIPELINE_STATISTICS)
            .query_count(count)
            .pipeline_statistics(PIPELINE_STATISTICS);
        Self::new(ctx, &info, count, PIPELINE_STATISTICS_COUNT)
    }

    fn new(
        ctx: &Arc<Context>,
        info: &vk::QueryPoolCreateInfo<'_>,
        count: u32,
        values_per_query: usize,
    ) -> Result<Self> {
        // SAFETY: a valid create info; the query type's feature was checked above.
        let pool =
            unsafe { ctx.device().create_query_pool(info, None) }.on(ctx, "vkCreateQueryPool")?;
        Ok(QueryPool {
            pool,
            count,
            values_per_query,
            ctx: Arc::clone(ctx),
        })
    }

    /// How many queries the pool holds.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// The value of every query, `N` values each (1 for timestamps,
    /// [`PIPELINE_STATISTICS_COUNT`] for statistics), once the submission that wrote
    /// them has completed.
    pub fn results<const N: usize>(&self) -> Result<Vec<[u64; N]>> {
        assert_eq!(N, self.values_per_query, "values per query");
        let mut values = vec![[0u64; N]; self.count as usize];
        // SAFETY: `values` holds `count` queries of `N` 64-bit values each, the stride
        // ash passes; the caller waited for the submission, so WAIT returns at once.
        unsafe {
            self.ctx.device().get_query_pool_results(
                self.pool,
                0,
                &mut values,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .on(&self.ctx, "vkGetQueryPoolResults")?;
        Ok(values)
    }

    pub(crate) fn handle(&self) -> vk::QueryPool {
        self.pool
    }
}

impl Drop for QueryPool {
    fn drop(&mut self) {
        // SAFETY: owned here; no pending submission uses it (its owner waited).
        if let Some(device) = self.ctx.device_to_destroy_with() {
            unsafe { device.destroy_query_pool(self.pool, None) };
        }
    }
}
