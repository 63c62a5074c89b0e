# The tests labelled `slow`: those that take more than about five seconds on a loaded 2-core
# machine (the shared Quake levels, the oracle on large scenes, second builds, the browser).
# `ctest --test-dir build -LE slow -j2` leaves them out: the fast loop of CONTRIBUTING.md.
# The full suite (scripts/test.sh, CI) runs them all. ctest reads this file after every other
# test is known (tests/slow/CMakeLists.txt); tests.slow_labels checks each name is a test.
set(GBSP_SLOW_TESTS
    # second builds, installs, the browser, every source file
    pipeline.debug_release
    pipeline.install_reader
    pipeline.install_consumer
    pipeline.clang_format
    pipeline.hardening
    pipeline.depfile
    pipeline.man_help
    pipeline.gltf_validator
    pipeline.determinism
    browser.viewer_levels
    browser.viewer_bundled
    bench.endToEndScriptRunsOnce
    bench.visScriptRunsOnce
    # the command-line tools over every document and the shared levels
    cli.doc_examples
    cli.svg_leaves
    cli.json_schemas
    cli.bspinfo_usage
    models.cli
    bad.atomic_output
    gltf.shared_levels
    quake.verify.retrojam1_ericw
    quake.verify.q1_mountain
    ToolsTest.quakeLevelsCompileAndGiveValidDrawOrders
    submodelsSharedLevels.retrojam1HasOneModelPerBrushEntityAndAll351Entities
    # the oracle and the stages on the shared levels and on large generated scenes
    vis.visibilityCheck.findsNoViolationOnTheSharedLevels
    vis.computeVisibility.givesTheSameRowsForAnyThreadCount
    space.fill.noEntityOfASharedLevelSeesARemovedFragment
    space.tjunctions.noEntityEyeOfASharedLevelSeesACrack
    space.tjunctions.withoutTheStageTheSameRenderingFindsCracks
    portals.findLeak.theSharedLevelsAreSealed
    traceBox.theOracleFindsNoMismatchOnTheBundledAndQuakeLevels
    traceBox.agreesWithBruteForceOnRotatedBoxesAndWedges
    leafCells.volumesAddUpToTheBox
    cellSection.sectionsAtAHeightTileTheBoxesCut
    cellSection.aPointInsideEachSectionIsInItsLeaf
    partitionSvg.drawsOneLeafPolygonPerLeafTheCutMeets
    partitionSvg.visibleCountsFollowThePvsRows
    buildTree.deepConvexChainDoesNotOverflowTheStack
    verifyScenes.deepConvexChains
    verifyScenes.convexMeshes
    verifyScenes.randomPolygonSoups
    float32Scenes.generatedLevelsRotatedAndRounded
    float32Scenes.nearlyParallelPairs
    float32Scenes.roomsRotatedAndRounded
    float32Levels.quakeLevelsWithNodeTransformsSealAndVerify
    float32Levels.quakeLevelsRotatedAndRoundedVerifyAndKeepTheirSize)
set_tests_properties(${GBSP_SLOW_TESTS} PROPERTIES LABELS slow)
