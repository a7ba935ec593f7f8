    MRF.correctBoundaryVelocity(U);

    // granular: the momentum matrix is a function so that the nonlocal
    // coupling (viscosityFollowsU.H) can assemble it again with a newer
    // viscosity between pressure correctors
    const auto momentumMatrix = [&]()
    {
        tmp<fvVectorMatrix> tUEqn
        (
            fvm::ddt(rho, U) + fvm::div(rhoPhi, U)
          + MRF.DDt(rho, U)
          + turbulence->divDevRhoReff(dilatancy.stressDensity(rho), U)
         ==
            fvOptions(rho, U)
        );

        tUEqn.ref().relax();

        fvOptions.constrain(tUEqn.ref());

        return tUEqn;
    };

    fvVectorMatrix UEqn(momentumMatrix());

    if (pimple.momentumPredictor())
    {
        solve
        (
            UEqn
         ==
            fvc::reconstruct
            (
                (
                    mixture.surfaceTensionForce()
                  - ghf*fvc::snGrad(rho)
                  - fvc::snGrad(p_rgh)
                ) * mesh.magSf()
            )
        );

        fvOptions.correct(U);
    }
