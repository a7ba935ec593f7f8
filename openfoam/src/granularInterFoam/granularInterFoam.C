/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2011-2017 OpenFOAM Foundation
    Modified (granularInterFoam) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM.

    OpenFOAM is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    OpenFOAM is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

Application
    granularInterFoam

Group
    grpMultiphaseSolvers

Description
    interFoam for a granular material (phase 1, the mu(I) viscosity model
    "muI", linked in) and air (phase 2): two incompressible, isothermal
    immiscible fluids using a VOF (volume of fluid) phase-fraction based
    interface capturing approach, with optional mesh motion and mesh
    topology changes including adaptive re-meshing.

    Differences from interFoam v1912:
    - the viscosity is corrected once more after p exists (createFields.H),
      so that a pressure-dependent viscosity is right from the first step;
    - fvc::reconstruct's mesh-only part is made once (faceFluxReconstruct.H);
    - the granular extensions plug in at the places marked "granular:":
      pseudo-dilatancy (pseudoDilatancy.H) through alphaSuSp.H, pEqn.H and
      the density, and the nonlocal fluidity, a viscosity model of the
      muIViscosity library (muINonlocal) solved in mixture.correct().

\*---------------------------------------------------------------------------*/

#include "fvCFD.H"
#include "dynamicFvMesh.H"
#include "CMULES.H"
#include "EulerDdtScheme.H"
#include "localEulerDdtScheme.H"
#include "CrankNicolsonDdtScheme.H"
#include "subCycle.H"
#include "immiscibleIncompressibleTwoPhaseMixture.H"
#include "turbulentTransportModel.H"
#include "pimpleControl.H"
#include "fvOptions.H"
#include "CorrectPhi.H"
#include "fvcSmooth.H"
#include "pseudoDilatancy.H"
#include "faceFluxReconstruct.H"
#include "muI.H"
#include "profiling.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

int main(int argc, char *argv[])
{
    argList::addNote
    (
        "Solver for a granular material (mu(I) rheology) and air,"
        " two incompressible, isothermal immiscible fluids"
        " using VOF phase-fraction based interface capturing.\n"
        "With optional mesh motion and mesh topology changes including"
        " adaptive re-meshing."
    );

    #include "postProcess.H"

    #include "addCheckCaseOptions.H"
    #include "setRootCaseLists.H"
    #include "createTime.H"
    #include "createDynamicFvMesh.H"
    #include "initContinuityErrs.H"
    #include "createDyMControls.H"
    #include "createFields.H"
    #include "createAlphaFluxes.H"
    #include "initCorrectPhi.H"
    #include "createUfIfPresent.H"

    turbulence->validate();

    if (!LTS)
    {
        #include "CourantNo.H"
        #include "setInitialDeltaT.H"
    }

    // * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //
    Info<< "\nStarting time loop\n" << endl;

    while (runTime.run())
    {
        #include "readDyMControls.H"

        if (LTS)
        {
            #include "setRDeltaT.H"
        }
        else
        {
            #include "CourantNo.H"
            #include "alphaCourantNo.H"
            #include "viscousNo.H"
            #include "setDeltaT.H"
        }

        ++runTime;

        Info<< "Time = " << runTime.timeName() << nl << endl;

        // --- Pressure-velocity PIMPLE corrector loop
        while (pimple.loop())
        {
            if (pimple.firstIter() || moveMeshOuterCorrectors)
            {
                mesh.update();

                if (mesh.changing())
                {
                    // Do not apply previous time-step mesh compression flux
                    // if the mesh topology changed
                    if (mesh.topoChanging())
                    {
                        talphaPhi1Corr0.clear();
                    }

                    gh = (g & mesh.C()) - ghRef;
                    ghf = (g & mesh.Cf()) - ghRef;

                    MRF.update();

                    if (correctPhi)
                    {
                        // Calculate absolute flux
                        // from the mapped surface velocity
                        phi = mesh.Sf() & Uf();

                        #include "correctPhi.H"

                        // Make the flux relative to the mesh motion
                        fvc::makeRelative(phi, U);

                        mixture.correct();
                    }

                    if (checkMeshCourantNo)
                    {
                        #include "meshCourantNo.H"
                    }
                }
            }

            // granular: named scopes for the step profile (controlDict
            // profiling { active yes; }); a trigger costs nothing when off
            {
                addProfiling(alpha, "granular: phase fraction");

                #include "alphaControls.H"

                // granular: with dilatancy the phase fraction takes its
                // expansion source (alphaSuSp.H) and rho follows the
                // packing; off, this is interFoam's own code
                if (dilatancy.active())
                {
                    {
                        addProfiling(dilatancy, "granular: dilatancy");
                        dilatancy.correct();
                    }

                    #define GRANULAR_DILATANCY
                    #include "alphaEqnSubCycle.H"
                    #undef GRANULAR_DILATANCY

                    dilatancy.correctDensity(rho, rhoPhi);
                }
                else
                {
                    #include "alphaEqnSubCycle.H"
                }
            }

            // granular: the nonlocal fluidity equation, when the granular
            // phase's model is muINonlocal, is solved in here, between the
            // phase fraction and the momentum equation
            {
                addProfiling(viscosity, "granular: viscosity");
                mixture.correct();
            }

            if (pimple.frozenFlow())
            {
                continue;
            }

            addProfiling(momentum, "granular: momentum equation");
            #include "UEqn.H"
            endProfiling(momentum);

            // --- Pressure corrector loop
            {
                addProfiling(pressure, "granular: pressure correctors");
                #include "pEqnCoeffs.H"

                while (pimple.correct())
                {
                    #include "pEqn.H"
                }

                if (!correctPhi)
                {
                    rAU.clear();
                }
            }

            if (pimple.turbCorr())
            {
                turbulence->correct();
            }
        }

        runTime.write();

        runTime.printExecutionTime(Info);
    }

    Info<< "End\n" << endl;

    return 0;
}


// ************************************************************************* //
