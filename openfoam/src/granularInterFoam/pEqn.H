{
    if (correctPhi)
    {
        rAU.ref() = 1.0/UEqn.A();
    }
    else
    {
        rAU = 1.0/UEqn.A();
    }

    volVectorField HbyA(constrainHbyA(rAU()*UEqn.H(), U, p_rgh));
    surfaceScalarField phiHbyA
    (
        "phiHbyA",
        fvc::flux(HbyA)
      + MRF.zeroFilter(fvc::interpolate(rho*rAU())*fvc::ddtCorr(U, phi, Uf))
    );
    MRF.makeRelative(phiHbyA);

    if (p_rgh.needReference())
    {
        fvc::makeRelative(phiHbyA, U);
        adjustPhi(phiHbyA, U, p_rgh);
        fvc::makeAbsolute(phiHbyA, U);
    }

    // granular: "consistent yes" in PIMPLE is SIMPLEC. Under the eta_max
    // cap A is hundreds of times rho/dt, and PISO's mobility 1/A treats the
    // grains as a stiff Darcy medium: its pressure, and the viscosity mu p
    // made from it, are then far from the physical ones and Q moves with dt
    // (docs/coupling.md). SIMPLEC's 1/(A - H1) is the mobility of a cell
    // moving with its neighbours. Its ratio to 1/A is capped at
    // consistentMaxRatio: pimpleFoam's 10 by default, which undoes most of
    // the gain here; pysilo sets 1e4. rAUf below is SIMPLEC's when on.
    tmp<volScalarField> rAtU(rAU());

    const surfaceScalarField bodyForce
    (
        mixture.surfaceTensionForce() - ghf*fvc::snGrad(rho)
    );

    if (pimple.consistent())
    {
        const scalar maxRatio
        (
            pimple.dict().getOrDefault<scalar>("consistentMaxRatio", 10)
        );
        rAtU = 1.0/max(1.0/rAU() - UEqn.H1(), 1.0/(maxRatio*rAU()));

        const surfaceScalarField forceOld
        (
            (bodyForce - fvc::snGrad(p_rgh))*mesh.magSf()
        );
        const volScalarField rAUExcess(rAU() - rAtU());
        phiHbyA += fvc::interpolate(rAUExcess)*forceOld;
        HbyA += rAUExcess*fvc::reconstruct(forceOld);
    }

    surfaceScalarField rAUf("rAUf", fvc::interpolate(rAtU()));

    surfaceScalarField phig(bodyForce*rAUf*mesh.magSf());

    phiHbyA += phig;

    // Update the pressure BCs to ensure flux consistency
    constrainPressure(p_rgh, U, phiHbyA, rAUf, MRF);

    while (pimple.correctNonOrthogonal())
    {
        fvScalarMatrix p_rghEqn
        (
            fvm::laplacian(rAUf, p_rgh) == fvc::div(phiHbyA)
        );

        // granular: the dilatancy's div(U) = alpha1 s
        if (dilatancy.active())
        {
            p_rghEqn += dilatancy.dilatation(p_rgh, rho*gh);
        }

        p_rghEqn.setReference(pRefCell, getRefCellValue(p_rgh, pRefCell));

        p_rghEqn.solve(mesh.solver(p_rgh.select(pimple.finalInnerIter())));

        if (pimple.finalNonOrthogonalIter())
        {
            phi = phiHbyA - p_rghEqn.flux();

            p_rgh.relax();

            U = HbyA + rAtU()*fvc::reconstruct((phig - p_rghEqn.flux())/rAUf);
            U.correctBoundaryConditions();
            fvOptions.correct(U);
        }
    }

    #include "continuityErrs.H"

    // Correct Uf if the mesh is moving
    fvc::correctUf(Uf, U, phi);

    // Make the fluxes relative to the mesh motion
    fvc::makeRelative(phi, U);

    p == p_rgh + rho*gh;

    if (p_rgh.needReference())
    {
        p += dimensionedScalar
        (
            "p",
            p.dimensions(),
            pRefValue - getRefCellValue(p, pRefCell)
        );
        p_rgh = p - rho*gh;
    }

    if (!correctPhi)
    {
        rAU.clear();
    }
}
